"""Statistics of correlated time series.

block_average implements Flyvbjerg & Petersen's blocking method (J. Chem. Phys. 91,
461, 1989): consecutive samples are averaged in pairs, repeatedly; the naive standard
error of the block means grows with the block length until blocks are longer than the
correlation time, then stays flat. The first level whose estimate does not rise above
the previous one by more than that estimate's own uncertainty is taken as the plateau.
"""
import math

import numpy as np


def block_levels(x):
    """(block length, number of blocks, standard error, its uncertainty) per level."""
    x = np.asarray(x, dtype=float)
    levels = []
    length = 1
    while x.size >= 2:
        n = x.size
        var = x.var(ddof=1)
        se = math.sqrt(var / n)
        levels.append((length, n, se, se / math.sqrt(2.0 * (n - 1))))
        if n % 2:
            x = x[:-1]
        x = 0.5 * (x[0::2] + x[1::2])
        length *= 2
    return levels


def block_average(x, min_blocks=16):
    """Mean, standard error of the mean and the block length used.

    Raises ValueError when the series is too short to show a plateau with at least
    `min_blocks` blocks (its error would be an underestimate)."""
    x = np.asarray(x, dtype=float)
    if x.size < 2 * min_blocks:
        raise ValueError(f"{x.size} samples: block averaging needs at least {2 * min_blocks}")
    levels = [l for l in block_levels(x) if l[1] >= min_blocks]
    for (length, _, se, err), (_, _, se_next, _) in zip(levels, levels[1:]):
        if se_next - se < err:
            return float(x.mean()), se, length
    # No plateau within the levels that keep enough blocks: the series is shorter than
    # a few correlation times; report the largest estimate, flagged by its block length.
    length, _, se, _ = max(levels, key=lambda l: l[2])
    return float(x.mean()), se, length


def format_ensemble(e):
    """'mean ± sem' of an ensemble (or the one value, or '-')."""
    if e["n"] == 0:
        return "-"
    if e["n"] == 1 or not math.isfinite(e["sem"]):
        return f"{e['mean']:.3g} (1 seed)"
    return f"{e['mean']:.3g} ± {e['sem']:.2g}"


def by_phi_mu(rows):
    """Results-table rows grouped by (system.phi, contacts.mu)."""
    out = {}
    for r in rows:
        out.setdefault((round(r["system.phi"], 4), round(r["contacts.mu"], 4)), []).append(r)
    return out


def ensemble(values):
    """Mean, min, max and standard error over independent runs (e.g. seeds)."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"n": 0, "mean": math.nan, "min": math.nan, "max": math.nan, "sem": math.nan}
    sem = float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else math.nan
    return {"n": int(v.size), "mean": float(v.mean()), "min": float(v.min()), "max": float(v.max()),
            "sem": sem}
