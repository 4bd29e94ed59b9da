#!/usr/bin/python3
"""The overdamped integrator against velocity-Verlet at St = 0.01 and 1e-3, over the strain
window 1-2 that the St = 1e-3 runs reach (validation/overdamped/verlet_st1e-3_*.toml).

Every run directory under the sweep directories given (recursively) with a summary.json
and timeseries.csv is read (rate-controlled runs only); runs are grouped by flow, phi and mu, and within a group by integrator and St
(derived.stokes for Verlet). For each run: eta/eta_f averaged over strain 1-2 of its time
series, with its block-averaged standard error; for each group: the seed mean and the
seed-to-seed standard error, the overdamped mean's difference from each Verlet St, and z
(the difference over the combined seed errors). Only groups that have St = 1e-3 runs are
shown. Markdown to stdout.

Usage: overdamped_st1e-3_table.py SWEEP_DIR... [--window 1 2]
e.g.   cd results/validation/overdamped && overdamped_st1e-3_table.py overdamped_shear
       overdamped_uniaxial verlet_shear verlet_uniaxial verlet_st1e-3_shear
       verlet_st1e-3_uniaxial verlet_st1e-3_uniaxial_mu0
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from rheodem.figures import _read_timeseries  # noqa: E402
from rheodem.stats import block_average, ensemble  # noqa: E402


def runs(root):
    for d, _, files in os.walk(root):
        if "summary.json" in files and "timeseries.csv" in files:
            yield d


def window_mean(run_dir, start, end):
    ts = _read_timeseries(run_dir)
    s = ts["strain"]
    if s[-1] < end - 1e-9:
        return None
    x = ts["eta_rel"][(s >= start - 1e-9) & (s <= end + 1e-9)]
    mean, sem, _ = block_average(x, min_blocks=8)
    return mean, sem


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--window", type=float, nargs=2, default=[1.0, 2.0])
    args = ap.parse_args()
    start, end = args.window
    groups = {}
    for d in sorted(x for root in args.dirs for x in runs(root)):
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        p = s["parameters"]
        if p.get("control", {}).get("kind", "rate") != "rate":
            continue
        if p["integrator"] == "verlet":
            label = f"Verlet St {s['derived']['stokes']:.2g}"
        else:
            label = "overdamped"
        w = window_mean(d, start, end)
        if w is None:
            continue
        key = (p["flow"], round(p["phi"], 4), round(p["mu"], 4), round(p["k_n"], 1))
        groups.setdefault(key, {}).setdefault(label, []).append((p["seed"], w, d))
    print(f"eta/eta_f over strain {start:g}-{end:g}; per seed: mean +- block error; mean +- seed "
          "standard error; z = (overdamped - Verlet) / combined seed error.\n")
    print("| flow | phi | mu | source | per seed | mean | overdamped difference | z |")
    print("|---|---|---|---|---|---|---|---|")
    for key in sorted(groups):
        g = groups[key]
        if "Verlet St 0.001" not in g or "overdamped" not in g:
            continue
        flow, phi, mu, _ = key
        od = ensemble([w[0] for _, w, _ in g["overdamped"]])
        for label in sorted(g, key=lambda x: (x == "overdamped", x)):
            # The same seeds may appear in several sweeps (e.g. a refined rerun): keep the first.
            seen, rows = set(), []
            for seed, w, d in sorted(g[label]):
                if seed not in seen:
                    seen.add(seed)
                    rows.append((seed, w))
            e = ensemble([w[0] for _, w in rows])
            per_seed = ", ".join(f"{seed}: {w[0]:.4g} +- {w[1]:.2g}" for seed, w in rows)
            diff = z = "-"
            if label != "overdamped" and e["n"] and od["n"]:
                diff = f"{100 * (od['mean'] / e['mean'] - 1):+.1f} %"
                err = math.hypot(e["sem"], od["sem"]) if e["n"] > 1 and od["n"] > 1 else math.nan
                z = f"{(od['mean'] - e['mean']) / err:+.1f}" if err > 0 else "-"
            mean = f"{e['mean']:.4g} +- {e['sem']:.2g}" if e["n"] > 1 else f"{e['mean']:.4g}"
            print(f"| {flow} | {phi:g} | {mu:g} | {label} | {per_seed} | {mean} | {diff} | {z} |")


if __name__ == "__main__":
    main()
