#!/usr/bin/python3
"""The exact implicit springs against velocity-Verlet (validation/exact_springs.sh).

Per flow (shear; uniaxial extension in the deforming cell, the sweeps named *_uniaxial, and
in the generalised Kraynik-Reinelt cell, *_uniaxial_gkr; biaxial extension in that cell,
*_biaxial; shear at N = 1000, phi = 0.55, *_N1000_phi0.55; uniaxial extension at N = 1000,
*_uniaxial_N1000; shear with friction, mu = 1, at N = 1000, *_mu1_N1000; shear at N = 1000, phi = 0.57,
*_N1000_phi0.57) and integrator (velocity-Verlet at St 1e-3 too, verlet_st1e-3, and at dt = t_c/16,
verlet_tc16, the reference where the default step has no run, and at St 1e-3 and t_c/16,
verlet_st1e-3_tc16): steady eta/eta_f over each run's window, per seed (with its block error),
the mean over seeds with the seed-to-seed standard error, the difference from Verlet in
units of the combined error (z), and the wall time per unit strain (mean over seeds, one
core per run); then each extensional flow's Trouton ratio (its mean over the shear mean of
the same integrator, with both seed errors) beside the Newtonian value. Markdown to stdout.

Usage: exact_springs_table.py RESULTS_DIR
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from rheodem.stats import ensemble  # noqa: E402

KINDS = [("verlet", "velocity-Verlet, St 2.5e-3"), ("verlet_tc16", "velocity-Verlet, St 2.5e-3, dt = t_c/16"),
         ("verlet_st1e-3", "velocity-Verlet, St 1e-3"),
         ("verlet_st1e-3_tc16", "velocity-Verlet, St 1e-3, dt = t_c/16"),
         ("exact", "overdamped, exact springs"), ("linearised", "overdamped, linearised springs")]


def runs(results, kind):
    """(seed, eta mean, eta block error, seconds per unit strain) of each finished run."""
    out = []
    d = os.path.join(results, kind)
    for name in sorted(os.listdir(d)) if os.path.isdir(d) else []:
        try:
            with open(os.path.join(d, name, "summary.json")) as f:
                s = json.load(f)
        except (OSError, ValueError):
            continue
        if s["run"].get("stop") != "completed":
            continue
        eta = s["steady"]["averages"]["eta_rel"]
        cost = s["run"]["wall_seconds"] / s["run"]["final_strain"]
        out.append((s["parameters"]["seed"], eta["mean"], eta["sem"], cost))
    return out


FLOWS = [("shear", "", None), ("uniaxial extension (deforming cell)", "_uniaxial", 3.0),
         ("uniaxial extension (generalised Kraynik-Reinelt cell)", "_uniaxial_gkr", 3.0),
         ("biaxial extension (generalised Kraynik-Reinelt cell)", "_biaxial", 6.0),
         ("shear, N = 1000, phi = 0.55", "_N1000_phi0.55", None),
         ("shear, N = 1000, phi = 0.57", "_N1000_phi0.57", None),
         ("uniaxial extension, N = 1000 (generalised Kraynik-Reinelt cell)", "_uniaxial_N1000", None),
         ("shear, N = 1000, mu = 1", "_mu1_N1000", None)]


def main(results):
    means = {}
    for flow, suffix, _ in FLOWS:
        table = {k: runs(results, k + suffix) for k, _ in KINDS}
        if not any(table.values()):
            continue
        for kind, rows in table.items():
            if rows:
                means[(suffix, kind)] = ensemble([r[1] for r in rows])
        # The reference: velocity-Verlet at the default step, or at t_c/16 where the study
        # has only that (validation/verlet_dt_results.md).
        ref_kind = "verlet" if table["verlet"] else "verlet_tc16"
        ref = ensemble([r[1] for r in table[ref_kind]])
        print(f"### {flow}\n")
        print("| integrator | seeds: eta/eta_f (block error) | mean +- seed s.e. | vs Verlet | z | s per unit strain |")
        print("|---|---|---|---|---|---|")
        for kind, label in KINDS:
            rows = table[kind]
            if not rows:
                if kind == ref_kind or (suffix == "" and kind not in ("verlet_tc16", "verlet_st1e-3_tc16")) or \
                        (suffix, kind) == ("_uniaxial", "linearised"):  # (runs the study has)
                    print(f"| {label} | (no finished run) | | | | |")
                continue
            e = ensemble([r[1] for r in rows])
            seeds = ", ".join(f"{r[0]}: {r[1]:.3g} ({r[2]:.2g})" for r in rows)
            diff = z = ""
            # Against the reference over the seeds both have (where one has fewer, the
            # other's same seeds alone).
            common = {r[0] for r in rows} & {r[0] for r in table[ref_kind]}
            same = ensemble([r[1] for r in table[ref_kind] if r[0] in common])
            mine = ensemble([r[1] for r in rows if r[0] in common])
            if kind != ref_kind and same["n"] > 0:
                diff = f"{100 * (mine['mean'] / same['mean'] - 1):+.1f} %"
                combined = math.hypot(mine["sem"], same["sem"])
                z = f"{(mine['mean'] - same['mean']) / combined:+.1f}" if math.isfinite(combined) and combined > 0 else ""
            cost = sum(r[3] for r in rows) / len(rows)
            print(f"| {label} | {seeds} | {e['mean']:.3g} +- {e['sem']:.2g} | {diff} | {z} | {cost:.3g} |")
        print()
    rows = []
    for flow, suffix, newtonian in FLOWS:
        for kind, label in KINDS:
            e, shear = means.get((suffix, kind)), means.get(("", kind))
            if newtonian is None or e is None or shear is None:
                continue
            tr = e["mean"] / shear["mean"]
            err = tr * math.hypot(e["sem"] / e["mean"], shear["sem"] / shear["mean"])
            rows.append(f"| {flow} | {label} | {tr:.3g} +- {err:.2g} | {newtonian:g} | {100 * (tr / newtonian - 1):+.1f} % |")
    if rows:
        print("### Trouton's ratio (extensional over shear viscosity, seed means)\n")
        print("| flow | integrator | Tr | Newtonian | difference |")
        print("|---|---|---|---|---|")
        print("\n".join(rows))
        print()


if __name__ == "__main__":
    main(sys.argv[1])
