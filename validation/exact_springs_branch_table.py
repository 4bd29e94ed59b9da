#!/usr/bin/python3
"""The frictional inertialess step's length and its second solution branch (bench/LOG.md,
sixteenth, seventeenth and nineteenth rounds).

Sets, strain by strain, eta/eta_f and the sliding fraction of the runs in
validation/exact_springs/cholmod_branch/ (shear, N = 1000, phi 0.45, mu 1, the paper's
stiffness; each run's solver, scheme and the strain of its (sub-)steps read from its
config.toml: whole steps of 1e-3 down to 6.25e-5, the runs of the pcg whose sub-steps GMRES
stalls chose, and whole steps after the fix of the nineteenth round, *_kept_*) beside the default run (sub-steps of overdamped.friction_strain_step) and
velocity-Verlet (St 2.5e-3) of the same seed and packing
(validation/exact_springs/runs/{exact,verlet}_mu1_N1000/seedS). Markdown to stdout.

Usage: exact_springs_branch_table.py [STRAIN ...]   (default 0.1 0.14 0.2 0.26 0.3 0.4)
"""
import csv
import json
import os
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
RUNS = os.path.join(HERE, "exact_springs", "runs")
BRANCH = os.path.join(HERE, "exact_springs", "cholmod_branch")


def rows(path):
    """strain (rounded to 1e-3) -> time-series row, or {} where the run is missing."""
    try:
        with open(os.path.join(path, "timeseries.csv")) as f:
            return {round(float(r["strain"]), 3): r for r in csv.DictReader(f)}
    except OSError:
        return {}


def cell(series, strain, key):
    r = series.get(round(strain, 3))
    return f"{float(r[key]):.3g}" if r else ""


def label(path):
    """('solver, X strain per (sub-)step', X) from a run's resolved configuration; runs
    named *_kept_* are of the build whose midpoint keeps the springs of the contacts its
    predictor opens (bench/LOG.md, nineteenth round), the others of the builds before."""
    with open(os.path.join(path, "config.toml"), "rb") as f:
        od = tomllib.load(f)["overdamped"]
    step, bound = od["strain_step"], od.get("friction_strain_step", 0.0)
    scheme = ", Euler" if od.get("scheme") == "euler" else ""
    kept = ", opened contacts keep their springs" if "_kept_" in os.path.basename(path) else ""
    if bound > 0.0 and bound < step:
        return f"{od['solver']}{scheme}, sub-steps of {bound:g}{kept}", bound
    # Steps split without the bound: by halvings after failures (GMRES stalls, Newton).
    with open(os.path.join(path, "summary.json")) as f:
        split = json.load(f)["run"]["force_balance"]["substeps_per_step_mean"]
    stalls = f" (split by failures: {split:.3g} sub-steps per step)" if split > 1.05 else ""
    return f"{od['solver']}{scheme}, {step:g} per step{stalls}{kept}", step


def main(strains):
    runs = sorted(os.listdir(BRANCH)) if os.path.isdir(BRANCH) else []
    for seed in sorted({name.split("_")[0] for name in runs}):
        mine = [os.path.join(BRANCH, n) for n in runs if n.startswith(seed + "_")]
        cols = [(text, rows(p)) for (text, _), p in sorted(((label(p), p) for p in mine), key=lambda c: -c[0][1])]
        default = os.path.join(RUNS, "exact_mu1_N1000", seed)
        if os.path.isdir(default):
            cols.append((label(default)[0] + ", the default", rows(default)))
        cols.append(("velocity-Verlet, St 2.5e-3", rows(os.path.join(RUNS, "verlet_mu1_N1000", seed))))
        print(f"#### {seed}\n")
        print("| strain | " + " | ".join(c for c, _ in cols) + " |")
        print("|---" * (1 + len(cols)) + "|")
        for s in strains:
            print(f"| {s:g} | " + " | ".join(
                f"{cell(t, s, 'eta_rel')} ({cell(t, s, 'sliding_fraction')})" if t.get(round(s, 3)) else ""
                for _, t in cols) + " |")
        print()
        print("eta/eta_f (sliding fraction of the contacts)\n")


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or [0.1, 0.14, 0.2, 0.26, 0.3, 0.4])
