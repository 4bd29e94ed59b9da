#!/usr/bin/python3
"""The paper preset's integrators against each other at N = 3000, from the same packings.

The preset runs frictionless phi >= 0.58 with velocity-Verlet (St 2.5e-3, t_c/16); the
inertialess runs made there before (validation/paper/step_check/strain_step_*/) start
from the same packings. Runs from one packing follow each other for a strain of about
0.5-1 near jamming and then part (validation/strain_step_results.md), so the integrators'
difference is read off blocks of strain at the start, where both runs exist (an
unfinished inertialess run counts up to the strain it reached); the steady windows
(strain 1-4.5, independent samples by then) are set beside it with their block errors where
both runs finished. Markdown to stdout.

Usage: integrator_check.py [REFERENCE_RUNS [LABEL=DIR ...]]
  defaults: validation/paper/runs, and 1e-3= and 2.5e-4= the step_check directories
"""
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "python"))
from rheodem.runs import block_cells, read_eta_rows as load  # noqa: E402

BLOCKS = [(0.0, 0.1), (0.1, 0.25), (0.25, 0.5), (0.5, 1.0)]


def describe(s):
    p = s["parameters"]
    if p["integrator"] == "verlet":
        return f"velocity-Verlet, St {s['derived']['stokes']:.2g}, t_c/{s['derived']['contact_time_over_dt']:.0f}"
    return f"inertialess {p['overdamped']['scheme']}, {p['overdamped']['strain_step']:g} per step"


def main(args):
    ref_root = args[0] if args else os.path.join(HERE, "runs")
    others = [a.partition("=")[::2] for a in args[1:]] or [
        ("1e-3", os.path.join(HERE, "step_check", "strain_step_1e-3")),
        ("2.5e-4", os.path.join(HERE, "step_check", "strain_step_2.5e-4"))]
    for label, d in others:
        if not os.path.isdir(d):
            sys.exit(f"integrator_check.py: {label}={d}: not a directory")
    names = sorted({n for _, d in others for n in os.listdir(d) if os.path.isdir(os.path.join(d, n))})
    heads = " | ".join(f"{lo:g}-{hi:g}" for lo, hi in BLOCKS)
    print(f"| run | integrator | eta/eta_f over strain {heads} (vs reference) | mean difference | "
          "steady eta/eta_f (block error) | vs reference (z) | s per unit strain |")
    print("|---|---|" + "---|" * len(BLOCKS) + "---|---|---|---|")
    shown = 0
    for name in names:
        ref = load(os.path.join(ref_root, name))
        if ref is None:
            continue
        rrows, rs = ref
        rdone = rs["run"].get("stop") == "completed"
        for label, d in [("reference", ref_root)] + others:
            run = ref if label == "reference" else load(os.path.join(d, name))
            if run is None:
                continue
            rows, s = run
            cells, diffs = block_cells(rows, rrows, BLOCKS, label == "reference")
            mean = f"{100 * sum(diffs) / len(diffs):+.2f} %" if diffs else ""
            done = s["run"].get("stop") == "completed"
            steady, vs = "", ""
            if done:
                a = s["steady"]["averages"]["eta_rel"]
                steady = f"{a['mean']:.4g} ({a['sem']:.2g})"
                if label != "reference" and rdone:
                    ra = rs["steady"]["averages"]["eta_rel"]
                    z = (a["mean"] - ra["mean"]) / math.hypot(a["sem"], ra["sem"])
                    vs = f"{100 * (a['mean'] / ra['mean'] - 1):+.2f} % ({z:+.2f})"
            else:
                steady = f"(to strain {s['run']['final_strain']:.2f})"
            wall = sum(x["wall_seconds"] for x in s["run"]["sessions"])
            per = wall / s["run"]["final_strain"] if s["run"]["final_strain"] > 0 else float("nan")
            print(f"| {name} | {describe(s)} | " + " | ".join(cells) + f" | {mean} | {steady} | {vs} | {per:.0f} |")
            shown += 1
    if shown == 0:
        print("\n(no run of the step checks has its reference run in " + ref_root + " yet)")


if __name__ == "__main__":
    main(sys.argv[1:])
