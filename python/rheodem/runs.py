"""Run directories read for comparison: a run's viscosity against strain, and runs from one
packing set against a reference over blocks of strain (where near jamming two trajectories
still follow each other, before they part)."""
import csv
import json
import os


def read_eta_rows(run_dir):
    """(rows as (strain, eta_rel), summary) of a run directory; None where it has no
    readable summary.json and timeseries.csv."""
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            s = json.load(f)
        with open(os.path.join(run_dir, "timeseries.csv")) as f:
            rows = [(float(r["strain"]), float(r["eta_rel"])) for r in csv.DictReader(f)]
    except (OSError, ValueError, KeyError):
        return None
    return rows, s


def block_mean(rows, lo, hi):
    """Mean eta over the rows with lo < strain <= hi; None unless the run reached hi."""
    if not rows or rows[-1][0] < hi - 1e-9:
        return None
    vals = [e for s, e in rows if lo < s <= hi + 1e-9]
    return sum(vals) / len(vals) if vals else None


def block_cells(rows, ref_rows, blocks, is_reference):
    """Table cells of each block's mean ("40.11 (-0.20 %)" against the reference's, the bare
    mean for the reference itself; empty where either run stops short), and the fractional
    differences of the blocks both runs have."""
    cells, diffs = [], []
    for lo, hi in blocks:
        b, b0 = block_mean(rows, lo, hi), block_mean(ref_rows, lo, hi)
        if b is None or b0 is None:
            cells.append("")
        elif is_reference:
            cells.append(f"{b:.2f}")
        else:
            diffs.append(b / b0 - 1.0)
            cells.append(f"{b:.2f} ({100 * diffs[-1]:+.2f} %)")
    return cells, diffs
