#!/usr/bin/python3
"""Table of validation/dt_study.sh: steady eta/eta_f (block-averaged standard error),
its parts, St, rate_hat, dt and the cost per unit strain of each run."""
import json
import os
import sys

out = sys.argv[1]
rows = []
with open(os.path.join(out, "runs.txt")) as f:
    names = [l.split()[0] for l in f if l.strip()]
ref = None
for name in names:
    path = os.path.join(out, name, "summary.json")
    if not os.path.exists(path):
        print(f"{name}: no summary (run failed or not finished)")
        continue
    s = json.load(open(path))
    a = s["steady"]["averages"]
    d = s["derived"]
    r = {"name": name, "eta": a["eta_rel"]["mean"], "sem": a["eta_rel"]["sem"],
         "conv": a["eta_rel"]["sem_converged"], "lub": a["lub_xy"]["mean"], "con": a["contact_xy"]["mean"],
         "Z": a["Z"]["mean"], "St": d["stokes"], "rate_hat": d["rate_hat"], "dt": d["dt"],
         "tc_dt": d["contact_time_over_dt"], "td_dt": d["damping_time_over_dt"],
         "overlap": a["max_overlap"]["mean"],
         "wall_per_strain": s["run"]["wall_seconds"] / max(s["run"]["final_strain"], 1e-12)}
    rows.append(r)
    if name == "reference":
        ref = r
print("| run | St | rate_hat | dt | t_c/dt | t_damp/dt | eta/eta_f | SE | vs reference | Z | mean max overlap | wall s / strain (1 core) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    rel = (r["eta"] / ref["eta"] - 1) * 100 if ref else float("nan")
    print(f"| {r['name']} | {r['St']:.3g} | {r['rate_hat']:.2g} | {r['dt']:.3g} | {r['tc_dt']:.1f} | {r['td_dt']:.2f} | "
          f"{r['eta']:.2f} | {r['sem']:.2f}{'' if r['conv'] else ' (lower bound)'} | {rel:+.1f} % | {r['Z']:.2f} | "
          f"{r['overlap']:.2g} | {r['wall_per_strain']:.0f} |")
seeds = [r["eta"] for r in rows if r["name"] in ("reference", "seed2", "seed3")]
if len(seeds) > 1:
    import statistics
    print(f"\nseed-to-seed: mean {statistics.mean(seeds):.2f}, standard deviation {statistics.stdev(seeds):.2f} "
          f"({100 * statistics.stdev(seeds) / statistics.mean(seeds):.1f} %) over {len(seeds)} seeds")
