"""Continues a finished rheodem run from its checkpoint for a number of steps, in a
copy of its directory (the original is left untouched): the shared step of
bench/suite.py and bench/peers/lammps.py."""
import json
import os
import shutil
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.environ.get("RHEODEM_BIN", os.path.join(ROOT, "build", "rheodem"))  # RHEODEM_BIN: another build


# The overrides of a timed continuation: no checkpoints, and every thread pinned to its
# own CPU (also one thread: alone on the machine, a wandering thread loses its cache).
TIMING_SETS = ("output.checkpoint_interval=0", 'run.pin_threads="yes"')


def state_name(n, phi, mu):
    """The directory name bench/suite.py gives the state of one point."""
    return f"N{n}_phi{phi:.2f}_mu{mu:g}"


def read_summary(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


def continue_run(state, copy, steps, threads=1, sets=()):
    """Runs `steps` more steps of the run in `state` inside the fresh directory `copy`
    with extra `--set` overrides; returns the copy's summary."""
    s = read_summary(state)
    target = s["run"]["final_strain"] + steps * s["parameters"]["rate"] * s["derived"]["dt"]
    shutil.rmtree(copy, ignore_errors=True)
    os.makedirs(copy)
    for f in ("config.toml", "checkpoint.bin", "timeseries.csv"):
        shutil.copy(os.path.join(state, f), copy)
    args = [BIN, "run", os.path.join(copy, "config.toml"), "--resume", "-q", "-j", str(threads),
            "--set", f'output.dir="{copy}"', "--set", f"run.strain={target!r}"]
    for kv in sets:
        args += ["--set", kv]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"rheodem failed continuing {state} (status {r.returncode}):\n{r.stdout}{r.stderr}")
    return read_summary(copy)
