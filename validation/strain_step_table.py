#!/usr/bin/python3
"""The inertialess integrator's strain per step near jamming (validation/strain_step.sh).

Frictionless shear at N = 1000 at the paper's parameters, from one packing per seed: each
overdamped setting (scheme, strain per step) against velocity-Verlet at St 2.5e-3 and
dt = t_c/16 from the same packing. Runs from one packing follow each other for a strain of
about 0.5-1 before their trajectories part (near jamming the viscosity then wanders by
10 % and more over a unit of strain, far beyond the block errors of a window of one unit),
so the step's own error is read off the first part of the runs: the mean eta/eta_f over
blocks of strain, each block's difference from Verlet's and their mean. The steady window
(strain 1-2) is shown beside it with its block error: there the runs are independent
samples. Markdown to stdout.

Usage: strain_step_table.py STRAIN_STEP_RUNS EXACT_SPRINGS_RUNS
  (phi 0.57's default-step and Verlet runs, St 2.5e-3 and 1e-3, are those of
   validation/exact_springs.sh)
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from rheodem.runs import block_cells, read_eta_rows  # noqa: E402

# (title, directory, blocks of strain where the runs from one packing still follow each other)
GROUPS = [("shear, phi = 0.57", "phi0.57", [(0.0, 0.25), (0.25, 0.5), (0.5, 0.75), (0.75, 1.0)]),
          ("shear, phi = 0.60", "phi0.60", [(0.0, 0.1), (0.1, 0.25), (0.25, 0.5)]),
          ("shear, phi = 0.63", "phi0.63", [(0.0, 0.02), (0.02, 0.05), (0.05, 0.1)]),
          ("uniaxial extension (generalised Kraynik-Reinelt cell), phi = 0.58", "uniaxial_phi0.58",
           [(0.0, 0.05), (0.05, 0.1), (0.1, 0.2), (0.2, 0.3)]),
          ("uniaxial extension with friction, mu = 1 (generalised Kraynik-Reinelt cell), phi = 0.45",
           "uniaxial_mu1_phi0.45", [(0.0, 0.05), (0.05, 0.1), (0.1, 0.2), (0.2, 0.3)])]
SETTINGS = [("midpoint_1e-3", "midpoint, 1e-3 (the default)"), ("midpoint_5e-4", "midpoint, 5e-4"),
            ("midpoint_2.5e-4", "midpoint, 2.5e-4"), ("midpoint_1e-3_md0.0025", "midpoint, 1e-3, max_displacement 0.0025"),
            ("euler_1e-3", "Euler, 1e-3"), ("euler_5e-4", "Euler, 5e-4"),
            ("verlet_tc16", "velocity-Verlet, St 2.5e-3, t_c/16"), ("verlet_tc50", "velocity-Verlet, St 2.5e-3, t_c/50"),
            ("verlet_st1e-3_tc16", "velocity-Verlet, St 1e-3, t_c/16")]


def load(d):
    """(rows as (strain, eta), summary) of a finished run, or None."""
    r = read_eta_rows(d)
    return r if r is not None and r[1]["run"].get("stop") == "completed" else None


def run_dir(step_runs, exact_runs, group, seed, setting):
    if group == "phi0.57" and setting == "midpoint_1e-3":
        return os.path.join(exact_runs, "exact_N1000_phi0.57", f"seed{seed}")
    if group == "phi0.57" and setting in ("verlet_tc16", "verlet_st1e-3_tc16"):
        return os.path.join(exact_runs, f"{setting}_N1000_phi0.57", f"seed{seed}")
    return os.path.join(step_runs, group, f"seed{seed}", setting)


def main(step_runs, exact_runs):
    for title, group, blocks in GROUPS:
        for seed in (1, 2, 3):
            runs = {k: load(run_dir(step_runs, exact_runs, group, seed, k)) for k, _ in SETTINGS}
            ref = runs["verlet_tc16"]
            if ref is None or not any(v for k, v in runs.items() if k != "verlet_tc16"):
                continue
            names = " | ".join(f"{lo:g}-{hi:g}" for lo, hi in blocks)
            print(f"### {title}, seed {seed}\n")
            print(f"| setting | eta/eta_f over strain {names} (vs Verlet) | mean difference | steady eta/eta_f (block error) | "
                  "solves per step | sub-steps per step | s per unit strain |")
            print("|---|" + "---|" * len(blocks) + "---|---|---|---|---|")
            for key, label in SETTINGS:
                r = runs[key]
                if r is None:
                    continue
                rows, s = r
                cells, diffs = block_cells(rows, ref[0], blocks, r is ref)
                mean = f"{100 * sum(diffs) / len(diffs):+.2f} %" if diffs else ""
                eta = s["steady"]["averages"]["eta_rel"]
                steady = (f"{eta['mean']:.3g} ({eta['sem']:.2g})" if s["run"]["final_strain"] >= 2.0 - 1e-9
                          else f"(to strain {s['run']['final_strain']:g})")
                fb = s["run"].get("force_balance", {})
                solves = f"{fb['newton_solves_per_step_mean']:.2f}" if "newton_solves_per_step_mean" in fb else ""
                subs = f"{fb['substeps_per_step_mean']:.2f}" if "substeps_per_step_mean" in fb else ""
                cost = s["run"]["wall_seconds"] / s["run"]["final_strain"]
                print(f"| {label} | " + " | ".join(cells) + f" | {mean} | {steady} | {solves} | {subs} | {cost:.3g} |")
            print()


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
