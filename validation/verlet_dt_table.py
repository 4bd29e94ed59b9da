#!/usr/bin/python3
"""Velocity-Verlet's time step: runs at a longer step against the same runs (same
configuration, seed and packing) at the reference step, run by run.

Each argument is LABEL=DIR, DIR holding run directories (config.toml, summary.json,
timeseries.csv) named alike in every DIR; the first is the reference. Per run and setting:
dt and contact time / dt, the steady eta/eta_f over the run's window with its block error,
the difference from the reference and its z (the difference over the two block errors
combined: runs from one packing are correlated, so z overstates nothing), the sliding
fraction, Z and P / (eta_f g) with their differences, the shear stress row by row (RMS
relative difference over the whole run, which grows once the trajectories part), and the
wall time per unit strain. Markdown to stdout.

Usage: verlet_dt_table.py LABEL=REF_DIR LABEL=DIR [LABEL=DIR ...]
"""
import csv
import json
import math
import os
import sys


def load(run_dir):
    with open(os.path.join(run_dir, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(run_dir, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    return s, rows


def finished(run_dir):
    try:
        s, _ = load(run_dir)
    except (OSError, ValueError):
        return False
    return s["run"].get("stop") == "completed"


def seconds_per_strain(s):
    wall = sum(x["wall_seconds"] for x in s["run"]["sessions"])
    return wall / s["run"]["final_strain"]


def row_rms(ref_rows, rows, key):
    n = min(len(ref_rows), len(rows))
    num = sum((float(rows[i][key]) - float(ref_rows[i][key])) ** 2 for i in range(1, n))
    den = sum(float(ref_rows[i][key]) ** 2 for i in range(1, n))
    return math.sqrt(num / den) if den > 0 else float("nan")


def main(args):
    settings = []
    for a in args:
        label, _, d = a.partition("=")
        if not d or not os.path.isdir(d):
            sys.exit(f"verlet_dt_table.py: {a!r} is not LABEL=DIR with DIR a directory")
        settings.append((label, d))
    ref_label, ref_root = settings[0]
    names = sorted(n for n in os.listdir(ref_root) if finished(os.path.join(ref_root, n)))
    print("| run | setting | dt | t_c/dt | eta/eta_f (block error) | vs reference | z | sliding fraction | Z | "
          "P/(eta_f g) | sigma_xy row by row, RMS from reference | s per unit strain |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    diffs = {label: [] for label, _ in settings[1:]}
    for name in names:
        rs, rrows = load(os.path.join(ref_root, name))
        for label, root in settings:
            d = os.path.join(root, name)
            if not finished(d):
                continue
            s, rows = load(d)
            a, ra = s["steady"]["averages"], rs["steady"]["averages"]
            g_eta = s["parameters"]["rate"] * s["parameters"]["eta_f"]
            eta, se = a["eta_rel"]["mean"], a["eta_rel"]["sem"]
            if label == ref_label:
                vs, z, rms = "", "", ""
            else:
                diff = eta / ra["eta_rel"]["mean"] - 1.0
                zz = (eta - ra["eta_rel"]["mean"]) / math.hypot(se, ra["eta_rel"]["sem"])
                diffs[label].append(diff)
                vs, z, rms = f"{100 * diff:+.2f} %", f"{zz:+.2f}", f"{100 * row_rms(rrows, rows, 'sigma_xy'):.2g} %"
            dv = s["derived"]
            print(f"| {name} | {label} | {dv['dt']:.3g} | {dv['contact_time'] / dv['dt']:.1f} | {eta:.4g} ({se:.2g}) | "
                  f"{vs} | {z} | {a['sliding_fraction']['mean']:.4f} | {a['Z']['mean']:.4f} | "
                  f"{a['P']['mean'] / g_eta:.4g} | {rms} | {seconds_per_strain(s):.0f} |")
    for label, d in diffs.items():
        if d:
            mean = sum(d) / len(d)
            print(f"\n{label}: mean difference from {ref_label} {100 * mean:+.2f} % over {len(d)} runs "
                  f"(range {100 * min(d):+.2f} to {100 * max(d):+.2f} %)")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1:])
