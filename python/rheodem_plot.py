#!/usr/bin/python3
"""Plots of one rheodem run: viscosity by origin, contacts, normal stresses.

Usage: /usr/bin/python3 python/rheodem_plot.py RUN_DIR   (writes RUN_DIR/plots/*.png)
"""
import csv
import json
import os
import sys

import numpy as np


def read_timeseries(path):
    """The time series as a dict of numpy arrays, one per column.

    A last row without its newline that does not parse (a run killed mid-row) is left out
    with a warning, as `rheodem run --resume` does; any other malformed row raises
    ValueError naming the file and line.
    """
    with open(path, newline="") as f:
        text = f.read()
    lines = text.split("\n")
    if not lines[0]:
        raise ValueError(f"{path}:1: empty file, expected the time-series header")
    header = next(csv.reader([lines[0]]))
    torn_possible = not text.endswith("\n")
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        if not line:
            continue
        cells = line.split(",")
        try:
            row = [float(v) for v in cells]
        except ValueError:
            row = None
        if row is None or len(row) != len(header):
            if torn_possible and number == len(lines):
                print(f"warning: {path}:{number}: left out a torn last row", file=sys.stderr)
                break
            raise ValueError(f"{path}:{number}: malformed time-series row ({len(cells)} fields, "
                             f"{len(header)} expected): {line[:80]}")
        rows.append(row)
    data = np.array(rows, dtype=float).reshape(-1, len(header))
    return {name: data[:, k] for k, name in enumerate(header)}


# The scalar stress that defines each flow's viscosity (paper table 1).
SCALAR = {
    "shear": lambda ts, p: ts[f"{p}_xy"],
    "planar": lambda ts, p: ts[f"{p}_yy"] - ts[f"{p}_xx"],
    "uniaxial": lambda ts, p: ts[f"{p}_zz"] - ts[f"{p}_xx"],
    "biaxial": lambda ts, p: ts[f"{p}_xx"] - ts[f"{p}_zz"],
}
LABEL = {"shear": "$\\sigma_{xy}$", "planar": "$\\sigma_{yy}-\\sigma_{xx}$",
         "uniaxial": "$\\sigma_{zz}-\\sigma_{xx}$", "biaxial": "$\\sigma_{xx}-\\sigma_{zz}$"}


# Stress origins: the total, the fluid, the drag and one part per pair law (src/forces/
# pair_laws.hpp): every "<stem>_xx" column but the fabric's. An optional law's columns
# (the repulsion's "rep") are there only where the run used it.
PARTS = ("sigma", "fluid", "drag", "lub", "contact")
LAW_TITLES = {"lub": "lubrication", "contact": "contact", "rep": "repulsion"}


def parts_of(ts):
    """The stress origins this series holds, the paper's model's first."""
    stems = [c[:-3] for c in ts if c.endswith("_xx") and c != "A_xx"]
    return PARTS + tuple(p for p in stems if p not in PARTS)


def viscosity_parts(ts, rate, eta_f, flow="shear"):
    """eta/eta_f of each stress origin: the flow's scalar stress / (g eta_f)."""
    scalar = SCALAR[flow]
    return {part: scalar(ts, part) / (rate * eta_f) for part in parts_of(ts)}


def protocol_of(run_dir):
    """The run's [[protocol]] segments from its resolved config.toml ([] without one)."""
    path = os.path.join(run_dir, "config.toml")
    if not os.path.exists(path):
        return []
    import tomllib
    with open(path, "rb") as f:
        return tomllib.load(f).get("protocol", [])


def protocol_viscosity_parts(ts, protocol, eta_f):
    """Per row, eta/eta_f of each stress origin with the row's segment's flow and nominal
    rate (an oscillation's peak rate); NaN for general flows, whose eta_rel column holds
    the total."""
    seg = ts["segment"].astype(int)
    out = {part: np.full(seg.size, np.nan) for part in parts_of(ts)}
    for k, spec in enumerate(protocol):
        rows = seg == k
        rate = spec["amplitude"] * spec["frequency"] if "amplitude" in spec else spec["rate"]
        if spec["flow"] in SCALAR:
            for part, values in viscosity_parts(ts, rate, eta_f, spec["flow"]).items():
                out[part][rows] = values[rows]
        else:
            out["sigma"][rows] = ts["eta_rel"][rows]
    return out


def shear_viscosity_parts(ts, rate, eta_f):
    """eta/eta_f of each stress origin in shear (sigma_xy / (g eta_f))."""
    return viscosity_parts(ts, rate, eta_f, "shear")


def window_mean(ts, column, start, end):
    """Mean of a column over rows with start <= strain <= end."""
    s = ts["strain"]
    tol = 1e-9 * (end - start)
    mask = (s >= start - tol) & (s <= end + tol)
    return float(np.mean(ts[column][mask])) if mask.any() else float("nan")


def plot_run(run_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ts = read_timeseries(os.path.join(run_dir, "timeseries.csv"))
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    par = summary["parameters"]
    rate, eta_f = par["rate"], par["eta_f"]
    window = summary["steady"]["window"]
    out = os.path.join(run_dir, "plots")
    os.makedirs(out, exist_ok=True)
    title = (f"{par['flow']}, N = {par['N']}, $\\phi$ = {par['phi']}, $\\mu$ = {par['mu']}, "
             f"St = {summary['derived']['stokes']:.3g}")
    written = []

    flow = par["flow"] if par["flow"] in SCALAR else "shear"
    protocol = protocol_of(run_dir)
    parts = protocol_viscosity_parts(ts, protocol, eta_f) if protocol else viscosity_parts(ts, rate, eta_f, flow)
    fig, ax = plt.subplots(figsize=(6, 4))
    labels = dict(LAW_TITLES, sigma="total", fluid="fluid (2 $\\eta_f$ E)", drag="drag (Einstein)")
    skip = ts["strain"] > 0  # the first row holds the start-up relaxation of the packing
    optional = tuple(p for p in parts if p not in PARTS)
    for part in ("sigma", "lub", "contact") + optional + ("fluid", "drag"):
        ax.plot(ts["strain"][skip], parts[part][skip], label=labels.get(part, part),
                lw=1.2 if part == "sigma" else 0.9)
    ax.axvspan(window[0], window[1], color="0.9", zorder=0, label="averaging window")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xlabel("strain $\\dot\\gamma t$")
    if protocol:
        # Segment changes, and each segment's flow.
        seg = ts["segment"].astype(int)
        for k in range(1, len(protocol)):
            if (seg == k).any():
                ax.axvline(ts["strain"][np.argmax(seg == k)], color="0.5", ls=":", lw=0.8)
        for k, spec in enumerate(protocol):
            if (seg == k).any():
                x = ts["strain"][seg == k]
                label = spec["flow"] + (" (osc.)" if "amplitude" in spec else "")
                ax.text(0.5 * (x[0] + x[-1]), 1.02, label, transform=ax.get_xaxis_transform(),
                        ha="center", fontsize=7)
        ax.set_ylabel("$\\eta / \\eta_f$ of each segment's flow")
    else:
        ax.set_ylabel("$\\eta / \\eta_f$ = %s$/\\dot\\gamma\\eta_f$" % LABEL[flow])
    ax.set_title(title, fontsize=9, pad=14 if protocol else 6)
    ax.legend(fontsize=8)
    fig.tight_layout()
    for ext in ("png", "pdf"):
        path = os.path.join(out, f"viscosity.{ext}")
        fig.savefig(path, dpi=150)
        written.append(path)
    plt.close(fig)

    fig, axs = plt.subplots(1, 2, figsize=(9, 3.5))
    axs[0].plot(ts["strain"], ts["Z"], label="Z (contacts per particle)")
    axs[0].plot(ts["strain"], ts["sliding_fraction"], label="sliding fraction")
    axs[0].set_xlabel("strain")
    axs[0].legend(fontsize=8)
    stress_unit = rate * eta_f
    for col, lab in (("N1", "$N_1$"), ("N2", "$N_2$"), ("P", "$P$")):
        axs[1].plot(ts["strain"][skip], ts[col][skip] / stress_unit, label=lab)
    axs[1].set_xlabel("strain")
    axs[1].set_ylabel("stress / ($\\eta_f \\dot\\gamma$)")
    axs[1].legend(fontsize=8)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    path = os.path.join(out, "contacts_and_normal_stresses.png")
    fig.savefig(path, dpi=150)
    written.append(path)
    plt.close(fig)
    return written


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    for p in plot_run(sys.argv[1]):
        print(p)
