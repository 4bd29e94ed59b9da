#!/usr/bin/python3
"""Trouton's ratio Tr = eta_ext / eta_shear versus strain, from a shear run and an
extensional run at the same phi, mu and seed (paper figure 1(i)), and its steady
average over the extensional run's window (or the part of it both runs reached).

Usage: /usr/bin/python3 python/trouton.py SHEAR_DIR EXT_DIR
Writes EXT_DIR/trouton.csv and EXT_DIR/plots/trouton.png; prints the steady average.
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rheodem_plot import read_timeseries  # noqa: E402

NEWTONIAN = {"planar": 4.0, "uniaxial": 3.0, "biaxial": 6.0, "shear": 1.0, "general": 1.0}


def trouton(shear_dir, ext_dir):
    """(strain, eta_shear, eta_ext, Tr) on the extensional run's grid, and run metadata."""
    meta = {}
    for key, d in (("shear", shear_dir), ("ext", ext_dir)):
        with open(os.path.join(d, "summary.json")) as f:
            meta[key] = json.load(f)
    ps, pe = meta["shear"]["parameters"], meta["ext"]["parameters"]
    for k in ("phi", "mu", "seed", "N", "rate"):
        if ps[k] != pe[k]:
            raise SystemExit(f"trouton: runs differ in {k}: {ps[k]} (shear) vs {pe[k]} (extension)")
    if ps["flow"] != "shear":
        raise SystemExit(f"trouton: {shear_dir} is a {ps['flow']} run, not shear")
    ts, te = read_timeseries(os.path.join(shear_dir, "timeseries.csv")), read_timeseries(
        os.path.join(ext_dir, "timeseries.csv"))
    strain = te["strain"]
    keep = (strain > 0) & (strain <= ts["strain"][-1] + 1e-12)
    strain = strain[keep]
    eta_ext = te["eta_rel"][keep]
    eta_shear = np.interp(strain, ts["strain"], ts["eta_rel"])
    return strain, eta_shear, eta_ext, eta_ext / eta_shear, meta


def main(shear_dir, ext_dir):
    strain, es, ee, tr, meta = trouton(shear_dir, ext_dir)
    flow = meta["ext"]["parameters"]["flow"]
    w0, w1 = meta["ext"]["steady"]["window"]
    w1 = min(w1, strain[-1])
    mask = (strain >= w0 - 1e-9) & (strain <= w1 + 1e-9)
    with open(os.path.join(ext_dir, "trouton.csv"), "w") as f:
        f.write("strain,eta_shear,eta_ext,Tr\n")
        for row in zip(strain, es, ee, tr):
            f.write(",".join("%.10g" % v for v in row) + "\n")
    steady = float(np.mean(ee[mask]) / np.mean(es[mask])) if mask.any() else float("nan")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(os.path.join(ext_dir, "plots"), exist_ok=True)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(strain, tr, lw=1)
    ax.axhline(NEWTONIAN.get(flow, 1.0), color="k", ls="--", lw=0.8, label="Newtonian")
    ax.axvspan(w0, w1, color="0.9", zorder=0)
    ax.set_xlabel("strain")
    ax.set_ylabel("Tr = $\\eta_{%s}/\\eta_{shear}$" % flow)
    ax.set_ylim(0, 3 * NEWTONIAN.get(flow, 1.0))
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(ext_dir, "plots", "trouton.png"), dpi=150)
    plt.close(fig)
    print(f"{flow}: steady Tr = {steady:.3f} over strain {w0:g} to {w1:.3g} "
          f"(eta_ext/eta_f = {np.mean(ee[mask]):.3f}, eta_shear/eta_f = {np.mean(es[mask]):.3f}; "
          f"Newtonian {NEWTONIAN.get(flow)})")
    return steady


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
