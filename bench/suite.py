#!/usr/bin/python3
"""End-to-end throughput of rheodem in steady shear.

For every N x phi x mu of the grid it
  1. builds a random packing and shears it through a start-up strain (2 threads),
     so that the contact network has formed: the timing is not taken on the first
     steps of a fresh packing;
  2. continues that state from its checkpoint for a fixed number of particle-steps
     on 1 and on 2 threads, `--repeats` times each, and keeps the best time (the
     machine's noise only ever slows a run down); with --interleave the repeats run
     in cycles over all points, so a slow spell of a shared machine costs every point
     one sample rather than one point all of them;
  3. records particle-steps per second, per core, the 2-thread speedup, the contact
     number Z and lubricated-pair count of the timed state, and the peak resident
     memory per particle.

One JSON file (machine, compiler, revision, settings, every figure) goes to
bench/results/, a line per point to bench/history.jsonl, and a Markdown table to
standard output.

Usage: bench/suite.py [--n 1000 3000 12000 50000] [--phi 0.50 0.58] [--mu 0 1]
                      [--startup-strain 0.1] [--work DIR] [--keep-states] [--interleave] [--quick]
"""
import argparse
import datetime
import json
import os
import platform
import shutil
import subprocess
import sys
import time

from continue_run import BIN, ROOT, TIMING_SETS, continue_run, state_name  # noqa: E402


def machine():
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = None
    try:
        with open("/proc/meminfo") as f:
            mem = int(f.readline().split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_bytes": mem,
            "kernel": platform.release(), "hostname": platform.node()}


def compiler():
    cache = os.path.join(ROOT, "build", "CMakeCache.txt")
    cxx, flags = "c++", ""
    try:
        with open(cache) as f:
            for line in f:
                if line.startswith("CMAKE_CXX_COMPILER:"):
                    cxx = line.split("=", 1)[1].strip()
                if line.startswith("CMAKE_CXX_FLAGS_RELEASE:"):
                    flags = line.split("=", 1)[1].strip()
    except OSError:
        pass
    try:
        version = subprocess.run([cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        version = cxx
    return {"compiler": version, "release_flags": flags}


def revision():
    r = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip()
    return r.stdout.strip() + ("+dirty" if dirty else "")


def config_text(n, phi, mu, strain, outdir, rate):
    return f"""# written by bench/suite.py
[system]
N = {n}
phi = {phi}
seed = 1
[contacts]
mu = {mu}
[flow]
type = "shear"
rate = {rate}
[run]
strain = {strain}
window = [0.0, {strain}]
[output]
dir = "{outdir}"
interval = {strain / 5}
dump_interval = 0
checkpoint_interval = {strain}
"""


def core_latency():
    """One-way core-to-core latency in ns (None if the helper is not built)."""
    exe = os.path.join(ROOT, "build", "bench", "rheodem_core_latency")
    if not os.access(exe, os.X_OK) or (os.cpu_count() or 1) < 2:
        return None
    r = subprocess.run([exe], capture_output=True, text=True)
    try:
        return float(r.stdout.strip())
    except ValueError:
        return None


def run(args, quiet=True):
    r = subprocess.run([BIN] + args, capture_output=True, text=True)
    if r.returncode != 0:
        sys.stderr.write(r.stdout + r.stderr)
        raise RuntimeError("rheodem " + " ".join(args) + f" failed with status {r.returncode}")
    return r


def last_row(d):
    with open(os.path.join(d, "timeseries.csv")) as f:
        lines = [l for l in f if l.strip() and not l.startswith("#")]
    head = lines[0].strip().split(",")
    return dict(zip(head, map(float, lines[-1].strip().split(","))))


def timed(state, threads, steps):
    """One timing of `steps` more steps from the state's checkpoint (its run summary, with
    the revision of the build that ran it as `revision`)."""
    tmp = state + f".t{threads}"
    summary = continue_run(state, tmp, steps, threads, TIMING_SETS)
    r = dict(summary["run"], revision=summary.get("rheodem_revision", "unknown"))
    shutil.rmtree(tmp, ignore_errors=True)
    return r


def latency_range(p):
    v = [x for x in p.get("core_latency_ns_before_2_threads", []) if x is not None]
    return f"{min(v):.0f}-{max(v):.0f}" if v else "-"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, nargs="+", default=[1000, 3000, 12000, 50000])
    ap.add_argument("--phi", type=float, nargs="+", default=[0.50, 0.58])
    ap.add_argument("--mu", type=float, nargs="+", default=[0.0, 1.0])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--rate", type=float, default=0.02)
    ap.add_argument("--startup-strain", type=float, default=0.1)
    ap.add_argument("--particle-steps", type=float, default=3e7,
                    help="work per timing (steps = this / N, at least 100)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--work", default=os.path.join(ROOT, "build", "bench-work"))
    ap.add_argument("--keep-states", action="store_true", help="reuse start-up states found in --work")
    ap.add_argument("--interleave", action="store_true", help="time the points in cycles (see below)")
    ap.add_argument("--quick", action="store_true", help="N = 1000 only, short start-up (a smoke test)")
    a = ap.parse_args()
    if a.quick:
        a.n, a.phi, a.mu, a.startup_strain, a.particle_steps, a.repeats = [1000], [0.58], [1.0], 0.01, 3e6, 1
    if not os.access(BIN, os.X_OK):
        sys.exit(f"{BIN} not found: run scripts/build first")
    os.makedirs(a.work, exist_ok=True)

    points, states = [], []
    t_begin = time.time()
    grid = [(n, phi, mu) for n in a.n for phi in a.phi for mu in a.mu]
    for k, (n, phi, mu) in enumerate(grid):
        name = state_name(n, phi, mu)
        state = os.path.join(a.work, name)
        if not (a.keep_states and os.path.exists(os.path.join(state, "checkpoint.bin"))):
            shutil.rmtree(state, ignore_errors=True)
            os.makedirs(state)
            with open(os.path.join(state, "config.toml"), "w") as f:
                f.write(config_text(n, phi, mu, a.startup_strain, state, a.rate))
            t0 = time.time()
            run(["run", os.path.join(state, "config.toml"), "-q", "-j", "2"])
            print(f"[{k + 1}/{len(grid)}] {name}: start-up to strain {a.startup_strain} "
                  f"in {time.time() - t0:.0f} s", file=sys.stderr, flush=True)
        row = last_row(state)
        steps = max(100, int(a.particle_steps / n))
        points.append({"N": n, "phi": phi, "mu": mu, "startup_strain": a.startup_strain, "timed_steps": steps,
                       "Z": row.get("Z"), "eta_rel": row.get("eta_rel"), "max_overlap": row.get("max_overlap"),
                       "core_latency_ns_before_2_threads": [], "samples": {str(t): [] for t in a.threads}})
        states.append(state)

    # Each point is timed `repeats` times, keeping the fastest: one after the other, or with
    # --interleave in cycles over all points (the VM's speed drifts over minutes, so a slow
    # spell then costs every point one sample instead of one point all of its samples).
    order = ([(c, k) for c in range(a.repeats) for k in range(len(grid))] if a.interleave
             else [(c, k) for k in range(len(grid)) for c in range(a.repeats)])
    best = {}
    for c, k in order:
        point, state = points[k], states[k]
        for t in a.threads:
            if t > 1:
                point["core_latency_ns_before_2_threads"].append(core_latency())
            r = timed(state, t, point["timed_steps"])
            point["samples"][str(t)].append(r["particle_steps_per_second"])
            if (k, t) not in best or r["wall_seconds"] < best[(k, t)]["wall_seconds"]:
                best[(k, t)] = r
        print(f"[cycle {c + 1}/{a.repeats}, {k + 1}/{len(grid)}] {os.path.basename(state)}: " + ", ".join(
            f"{t} thr {point['samples'][str(t)][-1]:.3g}" for t in a.threads), file=sys.stderr, flush=True)
    for k, point in enumerate(points):
        for t in a.threads:
            r = best[(k, t)]
            point[f"particle_steps_per_s_{t}_threads"] = r["particle_steps_per_second"]
            point[f"particle_steps_per_s_per_core_{t}_threads"] = r["particle_steps_per_second_per_thread"]
            point[f"peak_rss_bytes_per_particle_{t}_threads"] = r.get("peak_rss_bytes_per_particle")
            point[f"neighbour_builds_{t}_threads"] = r["neighbour_builds"]
            point[f"thread_pinning_{t}_threads"] = r.get("thread_pinning")
        if 1 in a.threads and 2 in a.threads:
            point["speedup_2_threads"] = point["particle_steps_per_s_2_threads"] / point["particle_steps_per_s_1_threads"]

    # The revision is that of the build timed (RHEODEM_BIN may be another checkout's), the
    # repository's beside it.
    timed_revisions = sorted({r["revision"] for r in best.values()})
    result = {"date": datetime.date.today().isoformat(), "revision": "/".join(timed_revisions),
              "suite_revision": revision(), "binary": BIN, "machine": machine(),
              "build": compiler(), "settings": {"rate": a.rate, "startup_strain": a.startup_strain,
                                                "particle_steps_per_timing": a.particle_steps,
                                                "repeats": a.repeats, "interleaved": a.interleave, "flow": "shear",
                                                "thread_pinning": "run.pin_threads = \"yes\" (one CPU per thread)",
                                                "parameters": "paper defaults (k_n 5e4, eta_f 0.1, a 0.5, "
                                                              "h_cut 0.05a, h_min 0.001a, auto dt)"},
              "wall_seconds": time.time() - t_begin, "points": points}
    # Linear scaling: cost per particle-step relative to the smallest N, per phi and mu.
    for p in points:
        ref = [q for q in points if q["phi"] == p["phi"] and q["mu"] == p["mu"]]
        small = min(ref, key=lambda q: q["N"])
        if 1 in a.threads:
            p["cost_relative_to_smallest_N"] = small["particle_steps_per_s_1_threads"] / p["particle_steps_per_s_1_threads"]
    outdir = os.path.join(ROOT, "bench", "results")
    os.makedirs(outdir, exist_ok=True)
    out = os.path.join(outdir, f"suite-{result['date']}-{result['revision']}{'-quick' if a.quick else ''}.json")
    with open(out, "w") as f:
        json.dump(result, f, indent=1)
    if not a.quick:
        with open(os.path.join(ROOT, "bench", "history.jsonl"), "a") as f:
            for p in points:
                f.write(json.dumps({"date": result["date"], "revision": result["revision"],
                                    "cpu": result["machine"]["cpu"], "benchmark": "suite", **p}) + "\n")
    print(f"| N | phi | mu | Z | 1 thread | 2 threads | speedup | core-to-core ns | cost vs smallest N | RSS/particle |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for p in points:
        one = p.get("particle_steps_per_s_1_threads", float("nan"))
        two = p.get("particle_steps_per_s_2_threads", float("nan"))
        rss = p.get("peak_rss_bytes_per_particle_1_threads") or float("nan")
        print(f"| {p['N']} | {p['phi']:.2f} | {p['mu']:g} | {p['Z']:.2f} | {one:.3g} | {two:.3g} | "
              f"{p.get('speedup_2_threads', float('nan')):.2f} | "
              f"{latency_range(p)} | "
              f"{p.get('cost_relative_to_smallest_N', float('nan')):.2f} | "
              f"{rss:.0f} B |")
    print(f"\nresults in {out}")


if __name__ == "__main__":
    main()
