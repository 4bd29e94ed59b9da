#!/usr/bin/python3
"""The frictional inertialess step's second solution branch (bench/LOG.md, sixteenth round).

Sets, strain by strain, eta/eta_f and the sliding fraction of the direct-solver runs in
validation/exact_springs/cholmod_branch/ (seedS_stepX: shear, N = 1000, phi 0.45, mu 1, the
paper's stiffness, overdamped.solver = "cholmod" at X strain per step, run before that solver
was refused with friction) beside the default pcg run and velocity-Verlet (St 2.5e-3) of the
same seed and packing (validation/exact_springs/runs/{exact,verlet}_mu1_N1000/seedS).
Markdown to stdout.

Usage: exact_springs_branch_table.py [STRAIN ...]   (default 0.1 0.14 0.2 0.26 0.3 0.4)
"""
import csv
import os
import sys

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


def main(strains):
    runs = sorted(os.listdir(BRANCH)) if os.path.isdir(BRANCH) else []
    for seed in sorted({name.split("_")[0] for name in runs}):
        cols = [(f"cholmod, {name.split('_step')[1]} strain per step", rows(os.path.join(BRANCH, name)))
                for name in runs if name.startswith(seed + "_")]
        cols += [("pcg, 1e-3 strain per step", rows(os.path.join(RUNS, "exact_mu1_N1000", seed))),
                 ("velocity-Verlet, St 2.5e-3", rows(os.path.join(RUNS, "verlet_mu1_N1000", seed)))]
        print(f"#### {seed}\n")
        head = " | ".join(f"eta/eta_f: {c}" for c, _ in cols) + " | " + " | ".join(f"sliding: {c}" for c, _ in cols)
        print(f"| strain | {head} |")
        print("|---" * (1 + 2 * len(cols)) + "|")
        for s in strains:
            print(f"| {s:g} | " + " | ".join(cell(t, s, "eta_rel") for _, t in cols) + " | " +
                  " | ".join(cell(t, s, "sliding_fraction") for _, t in cols) + " |")
        print()


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or [0.1, 0.14, 0.2, 0.26, 0.3, 0.4])
