#!/usr/bin/python3
"""Wall time per unit strain: the overdamped integrator against velocity-Verlet.

For every phi x mu of the grid, at one N, in steady shear of the same model (rate g,
k_n, eta_f; the Verlet runs' mass sets St):
  1. a fresh packing is sheared with the overdamped integrator through a start-up strain
     (2 threads), so the contact network has formed;
  2. that state is continued from its checkpoint with the overdamped integrator for
     `--od-strain` on one thread: seconds per unit strain, steps, solver iterations;
  3. the same state starts new overdamped runs with other settings (`--od-variants`,
     scheme:strain_step) for `--od-strain`, one thread each;
  4. the same state starts a velocity-Verlet run (system.initial_state) for
     `--verlet-steps` steps on one thread: seconds per step. Verlet's cost per step does
     not depend on St, its steps per strain do (dt = min(t_c/25, half the damping time
     m_eff/(eta_f XA(h_min)))), so its seconds per strain are given for each St of
     `--stokes`, from `rheodem check`'s steps per strain.

One JSON file (machine, compiler, revision, settings, every figure) goes to bench/results/
and a Markdown table to standard output.

Usage: bench/integrators.py [--n 3000] [--phi 0.55 0.60] [--mu 0 1] [--stokes 0.01 0.001]
                            [--k-n 50000] [--startup-strain 0.5] [--od-strain 0.1] [--verlet-steps 2000]
"""
import argparse
import datetime
import json
import os
import re
import subprocess
import sys

from continue_run import BIN, ROOT, continue_run, read_summary
from suite import compiler, machine, revision

RATE = 0.02
K_N = 50000.0  # default contact stiffness (--k-n)
ETA_F = 0.5  # St = 0.01 at density 1, a = 0.5, g = 0.02


def model(n, phi, mu, strain, outdir, extra="", k_n=K_N):
    return f"""# written by bench/integrators.py
[system]
N = {n}
phi = {phi}
seed = 1
[fluid]
eta_f = {ETA_F}
[contacts]
mu = {mu}
k_n = {k_n}
[flow]
type = "shear"
rate = {RATE}
[run]
strain = {strain}
window = [0.0, {strain}]
contact_steps = 25.0
{extra}
[output]
dir = "{outdir}"
interval = {strain / 5}
dump_interval = 0
checkpoint_interval = {strain}
"""


def rheodem(args):
    r = subprocess.run([BIN] + args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("rheodem " + " ".join(args) + f" failed ({r.returncode}):\n{r.stdout}{r.stderr}")
    return r.stdout + r.stderr


def verlet_steps_per_strain(config, stokes):
    """Steps per unit strain of velocity-Verlet at this St (eta_f kept: the density moves)."""
    rho = stokes * ETA_F / (RATE * 0.25)
    out = rheodem(["check", config, "--set", 'run.integrator="verlet"', "--set", f"system.density={rho!r}",
                   "--set", "limits.enforce=false"])
    m = re.search(r"steps per unit strain\s*=\s*([0-9.e+]+)", out)
    return float(m.group(1))


def run_point(args, phi, mu):
    """Times both integrators at one (phi, mu); returns the point's record."""
    tag = f"N{args.n}_phi{phi}_mu{mu:g}" + ("" if args.k_n == K_N else f"_kn{args.k_n:g}")
    start = os.path.join(args.work, tag + "_startup")
    cfg = os.path.join(args.work, tag + ".toml")
    with open(cfg, "w") as f:
        f.write(model(args.n, phi, mu, args.startup_strain, start, 'integrator = "overdamped"', args.k_n))
    if not os.path.exists(os.path.join(start, "checkpoint.bin")):
        rheodem(["run", cfg, "-q", "-j", "2"])
    # Overdamped, one thread, from the start-up state.
    s0 = read_summary(start)
    od_steps = int(round(args.od_strain / (RATE * s0["derived"]["dt"])))
    od = continue_run(start, start + ".od", od_steps, 1, ["output.checkpoint_interval=0"])
    od_run = od["run"]
    od_sps = od_run["wall_seconds"] / (od_steps * RATE * s0["derived"]["dt"])
    # Other overdamped settings, one thread, new runs from the same state.
    variants = {}
    for v in args.od_variants:
        scheme, step, *tol = v.split(":")
        vd = os.path.join(args.work, f"{tag}_{scheme}_{step}" + (f"_tol{tol[0]}" if tol else ""))
        rheodem(["run", cfg, "-q", "-j", "1", "--set", f'system.initial_state="{start}/checkpoint.bin"',
                 "--set", f'overdamped.scheme="{scheme}"', "--set", f"overdamped.strain_step={step}",
                 *(["--set", f"overdamped.tolerance={tol[0]}"] if tol else []),
                 "--set", f"run.strain={args.od_strain!r}", "--set", f"run.window=[0.0, {args.od_strain!r}]",
                 "--set", f"output.interval={args.od_strain / 2!r}", "--set", "output.checkpoint_interval=0",
                 "--set", f'output.dir="{vd}"'])
        vs = read_summary(vd)
        strain = vs["run"]["steps_this_session"] / vs["derived"]["steps_per_strain"]
        variants[v] = {"seconds_per_strain": vs["run"]["wall_seconds"] / strain,
                       "iterations_mean": vs["run"].get("force_balance", {}).get("iterations_mean"),
                       "substeps_mean": vs["run"].get("force_balance", {}).get("substeps_per_step_mean")}
    # Velocity-Verlet, one thread, from the same state.
    vdir = os.path.join(args.work, tag + "_verlet")
    vcfg = os.path.join(args.work, tag + "_verlet.toml")
    with open(vcfg, "w") as f:
        f.write(model(args.n, phi, mu, 1.0, vdir, k_n=args.k_n))
    dt_v = float(re.search(r"time step dt \(auto\)\s*=\s*([0-9.e+-]+)", rheodem(["check", vcfg])).group(1))
    v_strain = args.verlet_steps * RATE * dt_v
    rheodem(["run", vcfg, "-q", "-j", "1", "--set", f'system.initial_state="{start}/checkpoint.bin"',
             "--set", f"run.strain={v_strain!r}", "--set", f"run.window=[0.0, {v_strain!r}]",
             "--set", f"output.interval={v_strain / 2!r}", "--set", "output.checkpoint_interval=0"])
    v_run = read_summary(vdir)["run"]
    v_per_step = v_run["wall_seconds"] / v_run["steps_this_session"]
    verlet = {}
    for st in args.stokes:
        sps = verlet_steps_per_strain(vcfg, st)
        verlet[str(st)] = {"steps_per_strain": sps, "seconds_per_strain": v_per_step * sps,
                           "speedup_overdamped": v_per_step * sps / od_sps}
    fb = od_run.get("force_balance", {})
    return {"N": args.n, "phi": phi, "mu": mu, "startup_strain": args.startup_strain,
                   "overdamped": {"seconds_per_strain": od_sps, "steps": od_steps,
                                  "steps_per_strain": 1.0 / (RATE * s0["derived"]["dt"]),
                                  "seconds_per_step": od_run["wall_seconds"] / od_steps,
                                  "iterations_mean": fb.get("iterations_mean"),
                                  "peak_rss_bytes": od_run.get("peak_rss_bytes"),
                                  "settings": od["parameters"].get("overdamped")},
                   "overdamped_variants": variants,
                   "verlet": {"seconds_per_step": v_per_step, "steps": v_run["steps_this_session"],
                              "particle_steps_per_second": v_run["particle_steps_per_second"],
                              "by_stokes": verlet}}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=3000)
    ap.add_argument("--phi", type=float, nargs="+", default=[0.55, 0.60])
    ap.add_argument("--mu", type=float, nargs="+", default=[0.0, 1.0])
    ap.add_argument("--k-n", type=float, default=K_N, help="contact stiffness k_n")
    ap.add_argument("--stokes", type=float, nargs="+", default=[0.01, 0.001])
    ap.add_argument("--startup-strain", type=float, default=0.5)
    ap.add_argument("--od-strain", type=float, default=0.1)
    ap.add_argument("--verlet-steps", type=int, default=2000)
    ap.add_argument("--od-variants", nargs="*", default=["euler:0.001", "midpoint:0.002"],
                    help="further overdamped settings SCHEME:STRAIN_STEP[:TOLERANCE] timed from the same state")
    ap.add_argument("--work", default=os.path.join(ROOT, "results", "bench-integrators"))
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    points = []
    for phi in args.phi:
        for mu in args.mu:
            tag = f"N{args.n}_phi{phi}_mu{mu:g}"
            try:
                points.append(run_point(args, phi, mu))
                print(f"done {tag}", file=sys.stderr)
            except RuntimeError as e:  # e.g. a state that jams: recorded, the grid goes on
                reason = str(e).strip().splitlines()[-2 if len(str(e).strip().splitlines()) > 1 else -1]
                points.append({"N": args.n, "phi": phi, "mu": mu, "failed": reason})
                print(f"failed {tag}: {reason}", file=sys.stderr)
    result = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "revision": revision(),
              "machine": machine(), "compiler": compiler(),
              "model": {"rate": RATE, "k_n": args.k_n, "eta_f": ETA_F, "viscous_stiffness": ETA_F * 0.5 * RATE / args.k_n},
              "points": points}
    out_dir = os.path.join(ROOT, "bench", "results")
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, f"integrators-{datetime.date.today()}-{result['revision']}.json")
    with open(path, "w") as f:
        json.dump(result, f, indent=1)
    print(f"| N | phi | mu | overdamped s/step | overdamped s/strain | CG iterations | Verlet s/step | "
          + " | ".join(f"Verlet s/strain (St {st:g}) | speed-up (St {st:g})" for st in args.stokes) + " |")
    print("|---|---|---|---|---|---|---|" + "---|---|" * len(args.stokes))
    for p in points:
        if "failed" in p:
            print(f"| {p['N']} | {p['phi']:g} | {p['mu']:g} | failed: {p['failed']} |")
            continue
        o, v = p["overdamped"], p["verlet"]
        cells = " | ".join(f"{v['by_stokes'][str(st)]['seconds_per_strain']:.3g} | "
                           f"{v['by_stokes'][str(st)]['speedup_overdamped']:.3g}" for st in args.stokes)
        it = o["iterations_mean"]
        print(f"| {p['N']} | {p['phi']:g} | {p['mu']:g} | {o['seconds_per_step']:.3g} | {o['seconds_per_strain']:.3g} | "
              f"{it:.0f} | {v['seconds_per_step']:.3g} | {cells} |")
    if args.od_variants:
        print("\n| N | phi | mu | " + " | ".join(f"overdamped {v} s/strain" for v in args.od_variants) + " |")
        print("|---|---|---|" + "---|" * len(args.od_variants))
        for p in points:
            if "failed" in p:
                continue
            print(f"| {p['N']} | {p['phi']:g} | {p['mu']:g} | "
                  + " | ".join(f"{p['overdamped_variants'][v]['seconds_per_strain']:.3g}" for v in args.od_variants) + " |")
    print(f"\nresults: {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
