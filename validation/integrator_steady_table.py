#!/usr/bin/python3
"""The paper preset's two integrators in the steady state (validation/integrator_steady.sh).

Frictionless shear at phi 0.60, N = 1000, the paper's parameters, seeds 1-3 from one packing
each: the inertialess midpoint scheme at 2.5e-4 strain per step against velocity-Verlet at
St 2.5e-3, dt = t_c/16. Per seed and integrator: eta/eta_f over each unit of strain of the
window (the runs are independent samples there: near jamming the viscosity wanders by
more than a window's block error), the steady mean over the window with its block error,
Z and P / (eta_f g); then per integrator the mean over seeds with the error from the
seeds' scatter (the standard error of the seeds' window means), and the difference of the
two with its error. Markdown to stdout.

Usage: integrator_steady_table.py RUNS_DIR   (RUNS_DIR/seedK/{midpoint_2.5e-4,verlet_tc16})
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from rheodem.runs import block_mean, read_eta_rows  # noqa: E402
from rheodem.stats import ensemble  # noqa: E402

SETTINGS = [("midpoint_1e-3", "inertialess midpoint, 1e-3 per step"),
            ("midpoint_5e-4", "inertialess midpoint, 5e-4 per step"),
            ("midpoint_2.5e-4", "inertialess midpoint, 2.5e-4 per step"),
            ("verlet_tc16", "velocity-Verlet, St 2.5e-3, t_c/16")]


def main(root):
    seeds = sorted(d for d in os.listdir(root) if d.startswith("seed") and os.path.isdir(os.path.join(root, d)))
    window_means = {key: {} for key, _ in SETTINGS}  # by seed
    header_done = False
    # Every run is read over one window: the longest any finished run has (the script's).
    window, skipped = None, []
    for seed in seeds:
        for key, _ in SETTINGS:
            r = read_eta_rows(os.path.join(root, seed, key))
            if r is not None and r[1]["run"].get("stop") == "completed":
                w = tuple(r[1]["steady"]["window"])
                window = w if window is None or w[1] > window[1] else window
    for seed in seeds:
        for key, label in SETTINGS:
            r = read_eta_rows(os.path.join(root, seed, key))
            if r is None or r[1]["run"].get("stop") != "completed":
                continue
            rows, s = r
            lo, hi = s["steady"]["window"]
            if (lo, hi) != window:
                skipped.append(f"{seed}/{key} (window {lo:g}-{hi:g})")
                continue
            units = [(a, a + 1.0) for a in range(int(lo), int(hi))]
            if not header_done:
                heads = " | ".join(f"{a:g}-{b:g}" for a, b in units)
                print(f"| seed | integrator | eta/eta_f over strain {heads} | window {lo:g}-{hi:g} (block error) | "
                      "Z | P/(eta_f g) | s per unit strain |")
                print("|---|---|" + "---|" * len(units) + "---|---|---|---|")
                header_done = True
            cells = []
            for a, b in units:
                v = block_mean(rows, a, b)
                cells.append("" if v is None else f"{v:.1f}")
            avg = s["steady"]["averages"]
            eta = avg["eta_rel"]
            g_eta = s["parameters"]["rate"] * s["parameters"]["eta_f"]
            wall = sum(x["wall_seconds"] for x in s["run"]["sessions"])
            window_means[key][seed] = eta["mean"]
            print(f"| {seed} | {label} | " + " | ".join(cells) + f" | {eta['mean']:.2f} ({eta['sem']:.2g}) | "
                  f"{avg['Z']['mean']:.3f} | {avg['P']['mean'] / g_eta:.1f} | {wall / s['run']['final_strain']:.0f} |")
    print()
    if skipped:
        print(f"(not over the window {window[0]:g}-{window[1]:g}, left out: {', '.join(skipped)})\n")
    for key, label in SETTINGS:
        v = list(window_means[key].values())
        if v:
            e = ensemble(v)
            m, e = e["mean"], e["sem"]
            print(f"- {label}: {m:.2f} +- {e:.2g} over {len(v)} seeds")
    ref = window_means["verlet_tc16"]
    for key, label in SETTINGS[:-1]:
        common = sorted(set(window_means[key]) & set(ref))
        if not common:
            continue
        # Over the seeds both have: the ratio of the means, its error from the seeds' scatter.
        a, b = ensemble([window_means[key][k] for k in common]), ensemble([ref[k] for k in common])
        (m0, e0), (m1, e1) = (a["mean"], a["sem"]), (b["mean"], b["sem"])
        d = m0 / m1 - 1.0
        err = abs(m0 / m1) * math.hypot(e0 / m0, e1 / m1) if len(common) > 1 else float("nan")
        pairs = ", ".join(f"{k} {100 * (window_means[key][k] / ref[k] - 1):+.2f} %" for k in common)
        print(f"- {label} / velocity-Verlet - 1 over {len(common)} seeds: {100 * d:+.2f} % +- {100 * err:.2g} % "
              f"({pairs})")

if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
