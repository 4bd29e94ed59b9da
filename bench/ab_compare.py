#!/usr/bin/python3
"""Two builds of rheodem on the same steady state, alternating: whether a change kept the
explicit step's speed and its bits.

  bench/ab_compare.py --before OLD_BIN --after NEW_BIN --state DIR [--state DIR ...]
                      [--cycles 5] [--particle-steps 2e7] [--threads 1] [--json FILE]
                      [--strip-after]

Each --state is a start-up state kept by `bench/suite.py --keep-states` (config.toml,
checkpoint.bin, timeseries.csv, summary.json). Every cycle continues each state for the same
number of steps with the build before and the build after, one right after the other (a
shared VM's speed moves by tens of percent within minutes; two runs in the same spell do
not), and takes the ratio of their rates. After the cycles it compares the two builds'
final checkpoints byte for byte: they hold every particle's position, velocity, force and
every contact spring, and no revision, so they are equal exactly when the trajectories
are. Prints each cycle, then per state the median and range of the ratios (after /
before) and whether the bits agree.

Keys the build before does not know (added since: INERT_KEYS) are removed from its copy of
the configuration when they hold their inert defaults, and sections left empty with them;
a state that uses them cannot be compared. --strip-after removes them for the build after
too, where it is as old (the harness's noise: one build against a copy of itself).
"""
import argparse
import filecmp
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile


def read_summary(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


# Keys of config.toml that older builds refuse, by section, with the value that makes each
# inert (None: any value, where another key already switches its law off).
INERT_KEYS = {
    "repulsion": {"enabled": "false", "F0": None, "debye_length": None, "h_cut": None},
    "contacts": {"kr_over_kn": "0.0", "mu_roll": None},
    # (the inertialess integrator's frictional sub-step: inert in the velocity-Verlet
    # states the harness times)
    "overdamped": {"friction_strain_step": None},
}


def strip_inert_sections(text):
    """config.toml without the keys of INERT_KEYS (exiting where one is not inert), and
    without the sections that leaves empty."""
    out = []
    for block in re.split(r"(?m)^(?=\[)", text):
        m = re.match(r"\[([A-Za-z_]+)\]", block)
        inert = INERT_KEYS.get(m.group(1), {}) if m else {}
        lines = []
        for line in block.splitlines(keepends=True):
            kv = re.match(r"\s*([A-Za-z_0-9]+)\s*=\s*(.*?)\s*$", line)
            if kv and kv.group(1) in inert:
                want = inert[kv.group(1)]
                if want is not None and kv.group(2) != want:
                    sys.exit(f"ab_compare: the state sets [{m.group(1)}] {kv.group(1)} = {kv.group(2)}, not "
                             f"{want}; the build before cannot run it")
                continue
            lines.append(line)
        if m and not any(re.match(r"\s*[A-Za-z_0-9]+\s*=", l) for l in lines[1:]):
            continue  # a section of inert keys only
        out.extend(lines)
    return "".join(out)


def continue_with(binary, state, copy, steps, threads, strip):
    s = read_summary(state)
    target = s["run"]["final_strain"] + steps * s["parameters"]["rate"] * s["derived"]["dt"]
    shutil.rmtree(copy, ignore_errors=True)
    os.makedirs(copy)
    for f in ("checkpoint.bin", "timeseries.csv"):
        shutil.copy(os.path.join(state, f), copy)
    with open(os.path.join(state, "config.toml")) as f:
        text = f.read()
    with open(os.path.join(copy, "config.toml"), "w") as f:
        f.write(strip_inert_sections(text) if strip else text)
    args = [binary, "run", os.path.join(copy, "config.toml"), "--resume", "-q", "-j", str(threads),
            "--set", f'output.dir="{copy}"', "--set", f"run.strain={target!r}",
            "--set", "run.pin_threads=\"yes\""]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{binary} failed continuing {state} (status {r.returncode}):\n{r.stdout}{r.stderr}")
    run = read_summary(copy)["run"]  # this session's steps and wall time (the start-up's are not)
    return read_summary(copy)["parameters"]["N"] * run["steps_this_session"] / run["wall_seconds_this_session"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--before", required=True)
    ap.add_argument("--after", required=True)
    ap.add_argument("--state", required=True, action="append")
    ap.add_argument("--cycles", type=int, default=5)
    ap.add_argument("--particle-steps", type=float, default=2e7)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--json")
    ap.add_argument("--strip-after", action="store_true",
                    help="the build after is as old as the one before: remove the inert newer keys for it too")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="rheodem-ab-")
    results = {}
    for state in a.state:
        params = read_summary(state)["parameters"]
        if params.get("integrator", "verlet") != "verlet":
            sys.exit(f"ab_compare: {state} runs the {params['integrator']} integrator; the harness times the "
                     f"explicit step (and strips the inertialess keys the build before does not know)")
        n = params["N"]
        steps = max(100, int(a.particle_steps / n))
        results[state] = {"N": n, "steps": steps, "before": [], "after": [], "ratio": []}
    for cycle in range(a.cycles):
        for state, r in results.items():
            before = continue_with(a.before, state, os.path.join(work, "before"), r["steps"], a.threads, True)
            after = continue_with(a.after, state, os.path.join(work, "after"), r["steps"], a.threads, a.strip_after)
            r["before"].append(before)
            r["after"].append(after)
            r["ratio"].append(after / before)
            if cycle == a.cycles - 1:
                r["same_bits"] = filecmp.cmp(os.path.join(work, "before", "checkpoint.bin"),
                                             os.path.join(work, "after", "checkpoint.bin"), shallow=False)
            print(f"cycle {cycle + 1}: {os.path.basename(state.rstrip('/'))}: before {before:.3e}, "
                  f"after {after:.3e} particle-steps/s, ratio {after / before:.3f}", flush=True)
    print()
    print("| state | N | steps | before (median) | after (median) | after/before median [range] | same bits |")
    print("|---|---|---|---|---|---|---|")
    for state, r in results.items():
        print(f"| {os.path.basename(state.rstrip('/'))} | {r['N']} | {r['steps']} | "
              f"{statistics.median(r['before']):.3e} | {statistics.median(r['after']):.3e} | "
              f"{statistics.median(r['ratio']):.3f} [{min(r['ratio']):.3f}-{max(r['ratio']):.3f}] | "
              f"{'yes' if r['same_bits'] else 'NO'} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"before": a.before, "after": a.after, "threads": a.threads, "results": results}, f, indent=1)
    shutil.rmtree(work, ignore_errors=True)
    return 0 if all(r["same_bits"] for r in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
