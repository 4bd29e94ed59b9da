#!/usr/bin/python3
"""The paper preset's finished runs as a markdown table, beside the paper's fits.

Usage: validation/paper/table.py [RESULTS_CSV]   (default validation/paper/runs/results.csv)

One row per finished run: its flow, friction, volume fraction and seed, the steady relative
viscosity over the window with its block-averaged standard error, the paper's fitted
divergence alpha (1 - phi/phi_c)^(-beta) at that phi (fits.PAPER: the paper's Fig. 3
values, MODEL.md; given for shear rows only, extension being compared through the fits of
`rheodem fit`), the ratio of the two, and the run's wall time on one core; then the wall
time of all finished runs by integrator (the preset's so far).
"""
import csv
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "python"))
from rheodem import fits  # noqa: E402


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "runs", "results.csv")
    rows = list(csv.DictReader(open(path)))
    rows.sort(key=lambda r: (float(r["contacts.mu"]), r["flow.type"], float(r["system.phi"]), int(r["system.seed"])))
    print("| flow | mu | phi | seed | eta/eta_f (+- SEM) | paper fit | ours / paper | wall (min) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        mu, phi = float(r["contacts.mu"]), float(r["system.phi"])
        p = fits.PAPER["viscosity"].get(mu)
        eta, sem = float(r["eta_rel"]), float(r["eta_rel_sem"])
        paper = float(fits.viscosity_model(phi, p["alpha"], p["beta"], p["phi_c"])) if p and phi < p["phi_c"] and r["flow.type"] == "shear" else None
        print(f"| {r['flow.type']} | {mu:g} | {phi:g} | {r['system.seed']} | {eta:.3g} +- {sem:.2g} | "
              f"{'' if paper is None else f'{paper:.3g}'} | {'' if paper is None else f'{eta / paper:.3f}'} | "
              f"{float(r['wall_seconds']) / 60:.1f} |")
    # The preset's wall time so far: every finished run's, by integrator (one core each).
    by = {}
    for r in rows:
        k = r.get("param.integrator", "?")
        n, w = by.get(k, (0, 0.0))
        by[k] = (n + 1, w + float(r["wall_seconds"]))
    print()
    print("Wall time of the finished runs (one core each): " +
          "; ".join(f"{k}: {n} runs, {w / 3600:.2f} h" for k, (n, w) in sorted(by.items())) +
          f"; all: {sum(w for _, w in by.values()) / 3600:.2f} h.")


if __name__ == "__main__":
    main()
