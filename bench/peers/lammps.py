#!/usr/bin/python3
"""rheodem against LAMMPS (Debian's `lmp`) on the same state, N, phi and time step.

From a sheared rheodem state (a run directory with checkpoint.bin, e.g. one of
bench/suite.py's start-up states) this script
  1. writes the state as a LAMMPS data file (positions, radii, density, velocities,
     angular velocities, the tilted cell) by having rheodem dump it;
  2. runs, one core each, side by side:
       rheodem      lubrication + Cundall-Strack contacts + Stokes drag, velocity Verlet;
       LAMMPS lub   pair granular (hooke normal, linear_history tangential with
                    Coulomb friction, no damping) overlaid with pair lubricate/poly
                    (log terms on, FLD isotropic drag on, no volume-fraction
                    correction) with the same cutoff and inner regularisation, fix
                    deform xy erate with remap v, fix nve/sphere;
       LAMMPS lean  the same granular contacts with fix viscous drag and no
                    lubrication (a lean pair loop: what this machine can do);
  3. prints particle-steps per second of each and the ratios, and writes a JSON file.

The models are as close as Debian's LAMMPS allows; bench/peers/README.md lists every
difference. Usage: bench/peers/lammps.py RUN_DIR [--steps S] [--lmp lmp]
"""
import argparse
import datetime
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from continue_run import BIN, ROOT, TIMING_SETS, continue_run, read_summary  # noqa: E402


def dump_state(run_dir, work):
    """Continues the run by one step with a dump at every step; returns the last frame."""
    s = read_summary(run_dir)
    step_strain = s["parameters"]["rate"] * s["derived"]["dt"]
    d = os.path.join(work, "dumped")
    continue_run(run_dir, d, 1, 1, [f"output.dump_interval={step_strain!r}", "output.checkpoint_interval=0"])
    return d, parse_last_frame(os.path.join(d, "trajectory.lammpstrj"))


def parse_last_frame(path):
    with open(path) as f:
        lines = f.read().splitlines()
    starts = [k for k, l in enumerate(lines) if l.startswith("ITEM: TIMESTEP")]
    fr = lines[starts[-1]:]
    n = int(fr[3])
    bounds = [list(map(float, fr[5 + k].split())) for k in range(3)]
    head = fr[8].split()[2:]
    atoms = [dict(zip(head, map(float, l.split()))) for l in fr[9:9 + n]]
    return {"bounds": bounds, "atoms": atoms}


def write_data(frame, path, density):
    (xlo_b, xhi_b, xy), (ylo_b, yhi_b, xz), (zlo, zhi, yz) = frame["bounds"]
    xlo = xlo_b - min(0.0, xy, xz, xy + xz)
    xhi = xhi_b - max(0.0, xy, xz, xy + xz)
    ylo = ylo_b - min(0.0, yz)
    yhi = yhi_b - max(0.0, yz)
    atoms = frame["atoms"]
    with open(path, "w") as f:
        f.write("rheodem state for the LAMMPS peer benchmark\n\n")
        f.write(f"{len(atoms)} atoms\n2 atom types\n\n")
        f.write(f"{xlo!r} {xhi!r} xlo xhi\n{ylo!r} {yhi!r} ylo yhi\n{zlo!r} {zhi!r} zlo zhi\n")
        f.write(f"{xy!r} {xz!r} {yz!r} xy xz yz\n\nAtoms # sphere\n\n")
        for a in atoms:
            f.write(f"{int(a['id'])} {int(a['type'])} {2 * a['radius']!r} {density!r} "
                    f"{a['x']!r} {a['y']!r} {a['z']!r}\n")
        f.write("\nVelocities\n\n")
        for a in atoms:
            f.write(f"{int(a['id'])} {a['vx']!r} {a['vy']!r} {a['vz']!r} "
                    f"{a['omegax']!r} {a['omegay']!r} {a['omegaz']!r}\n")


def lammps_input(model, p, radii, dt, rate, skin, steps, warm):
    eta, kn, kt, mu = p["eta_f"], p["k_n"], p["k_t"], p["mu"]
    h_cut, h_min = p["h_cut_over_a"] * p["a"], p["h_min_over_a"] * p["a"]
    lines = ["units lj", "atom_style sphere", "boundary p p p", "comm_modify vel yes"]
    if model == "lub":
        lines.append("newton off  # required by pair lubricate/poly")
    lines += ["read_data state.data", f"neighbor {skin!r} bin", "neigh_modify every 1 delay 0 check yes"]
    gran = f"hooke {kn!r} 0.0 tangential linear_history {kt!r} 0.0 {mu!r}"
    if model == "lub":
        a1, a2 = radii
        inner_all = 2 * a1 + h_min
        outer_all = 2 * max(a1, a2) + h_cut
        lines.append(f"pair_style hybrid/overlay granular lubricate/poly {eta!r} 1 1 {inner_all!r} {outer_all!r} 1 0")
        lines.append(f"pair_coeff * * granular {gran}")
        for (ti, ri), (tj, rj) in [((1, a1), (1, a1)), ((1, a1), (2, a2)), ((2, a2), (2, a2))]:
            lines.append(f"pair_coeff {ti} {tj} lubricate/poly {ri + rj + h_min!r} {ri + rj + h_cut!r}")
    else:
        lines.append("pair_style granular")
        lines.append(f"pair_coeff * * {gran}")
        a1, a2 = radii
        lines.append(f"fix drag all viscous {6 * math.pi * eta * a1!r} scale 2 {a2 / a1!r}")
    lines += ["fix integrate all nve/sphere",
              f"fix shear all deform 1 xy erate {rate!r} remap v flip yes",
              f"timestep {dt!r}", "thermo_style custom step pe ke", "thermo 100000",
              f"run {warm}", f"run {steps}"]
    return "\n".join(lines) + "\n"


def run_lammps(lmp, work, text, n):
    inp = os.path.join(work, "in.bench")
    with open(inp, "w") as f:
        f.write(text)
    # On the same single CPU as rheodem's pinned thread (run_rheodem).
    cpu = min(os.sched_getaffinity(0))
    r = subprocess.run([lmp, "-in", inp, "-log", os.path.join(work, "log.lammps"), "-screen", "none"],
                       cwd=work, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"),
                       preexec_fn=lambda: os.sched_setaffinity(0, {cpu}))
    log = open(os.path.join(work, "log.lammps")).read() if os.path.exists(os.path.join(work, "log.lammps")) else ""
    if r.returncode != 0:
        sys.stderr.write(r.stdout + r.stderr + log[-3000:])
        raise RuntimeError("LAMMPS failed")
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", log)
    t, procs, steps, atoms = loops[-1]
    return {"seconds": float(t), "steps": int(steps), "procs": int(procs),
            "particle_steps_per_second": int(atoms) * int(steps) / float(t)}


def run_rheodem(run_dir, work, steps, threads=1):
    d = os.path.join(work, "rheodem")
    r = continue_run(run_dir, d, steps, threads, TIMING_SETS)["run"]
    shutil.rmtree(d)
    return {"seconds": r["wall_seconds"], "steps": r["steps_this_session"],
            "particle_steps_per_second": r["particle_steps_per_second"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--steps", type=int, default=0, help="timed steps (default: 1e7 particle-steps / N)")
    ap.add_argument("--lmp", default=shutil.which("lmp") or "lmp")
    ap.add_argument("--repeats", type=int, default=2, help="best of this many timings of each code")
    ap.add_argument("--tag", default="", help="appended to the result's file name (e.g. native for a RHEODEM_BIN build)")
    a = ap.parse_args()
    s = read_summary(a.run_dir)
    p = s["parameters"]
    n = p["N"]
    steps = a.steps or max(100, int(1e7 / n))
    work = tempfile.mkdtemp(prefix="rheodem-peer-")
    try:
        dumped, frame = dump_state(a.run_dir, work)
        radii = sorted({a_["radius"] for a_ in frame["atoms"]})
        if len(radii) != 2:
            sys.exit("the peer benchmark expects a bidisperse state")
        write_data(frame, os.path.join(work, "state.data"), p["density"])
        dt, rate = s["derived"]["dt"], p["rate"]
        skin = p["skin_over_a"] * p["a"]
        rev = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        out = {"date": datetime.date.today().isoformat(), "revision": rev, "N": n, "phi": p["phi"], "mu": p["mu"],
               "pinning": "rheodem run.pin_threads = \"yes\" and LAMMPS on the same CPU",
               "rheodem_binary": os.path.abspath(BIN),
               "dt": dt, "steps": steps, "state": os.path.abspath(a.run_dir)}
        best = {}
        for _ in range(a.repeats):
            for model in ("lub", "lean"):
                w = os.path.join(work, model)
                os.makedirs(w, exist_ok=True)
                shutil.copy(os.path.join(work, "state.data"), w)
                r = run_lammps(a.lmp, w, lammps_input(model, p, radii, dt, rate, skin, steps, warm=20), n)
                key = "lammps_" + model
                if key not in best or r["seconds"] < best[key]["seconds"]:
                    best[key] = r
            r = run_rheodem(a.run_dir, work, steps)
            if "rheodem" not in best or r["seconds"] < best["rheodem"]["seconds"]:
                best["rheodem"] = r
        out.update(best)
        out["ratio_rheodem_over_lammps_lub"] = best["rheodem"]["particle_steps_per_second"] / best["lammps_lub"]["particle_steps_per_second"]
        out["ratio_rheodem_over_lammps_lean"] = best["rheodem"]["particle_steps_per_second"] / best["lammps_lean"]["particle_steps_per_second"]
        print(f"N = {n}, phi = {p['phi']}, mu = {p['mu']}, dt = {dt:.4g}, {steps} steps, one core each:")
        for k in ("rheodem", "lammps_lub", "lammps_lean"):
            print(f"  {k:12s} {best[k]['particle_steps_per_second']:.3g} particle-steps/s")
        print(f"  rheodem / LAMMPS granular+lubricate/poly = {out['ratio_rheodem_over_lammps_lub']:.2f}")
        print(f"  rheodem / LAMMPS granular+viscous (no lubrication) = {out['ratio_rheodem_over_lammps_lean']:.2f}")
        os.makedirs(os.path.join(ROOT, "bench", "results"), exist_ok=True)
        path = os.path.join(ROOT, "bench", "results", f"peer-lammps-{out['date']}-N{n}-phi{p['phi']:.2f}-mu{p['mu']:g}{'-' + a.tag if a.tag else ''}.json")
        with open(path, "w") as f:
            json.dump(out, f, indent=1)
        print(f"results in {path}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
