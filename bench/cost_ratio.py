#!/usr/bin/python3
"""The cost per particle-step of a large system against a small one, measured in the same
spell: continuations of two states kept by `bench/suite.py --keep-states` run one after
the other, alternating, and the ratio of their rates is taken per cycle. On a shared VM
whose speed moves by tens of percent within minutes, separate best-of timings (as the
suite's) can put the two sizes in different spells; the per-cycle ratio cannot.

  bench/cost_ratio.py --work DIR [--small 1000] [--large 50000] [--phi 0.58] [--mu 1]
                      [--cycles 5] [--threads 1] [--json FILE]

prints each cycle's rates and ratio, then the median and range of the ratios (issue 5's
target: the large system's cost within 1.2x the small one's).
"""
import argparse
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import continue_run as cr  # noqa: E402

# Steps per continuation: about two seconds each at 1e7 particle-steps per second.
PARTICLE_STEPS = 2.0e7


def state_dir(work, n, phi, mu):
    d = os.path.join(work, cr.state_name(n, phi, mu))
    for f in ("config.toml", "checkpoint.bin", "timeseries.csv", "summary.json"):
        if not os.path.isfile(os.path.join(d, f)):
            sys.exit(f"cost_ratio: {d} has no {f}; make the states with "
                     f"bench/suite.py --work {work} --keep-states")
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", required=True, help="directory of the suite's kept states")
    ap.add_argument("--small", type=int, default=1000)
    ap.add_argument("--large", type=int, default=50000)
    ap.add_argument("--phi", type=float, default=0.58)
    ap.add_argument("--mu", type=float, default=1.0)
    ap.add_argument("--cycles", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--json", help="also write the figures to this file")
    a = ap.parse_args()
    if a.cycles < 1 or a.threads < 1 or a.small < 1 or a.large < 1:
        sys.exit("cost_ratio: --cycles, --threads, --small and --large must be positive")
    states = {n: state_dir(a.work, n, a.phi, a.mu) for n in (a.small, a.large)}
    copy = os.path.join(a.work, "cost_ratio_copy")
    rates = {a.small: [], a.large: []}
    ratios = []
    for c in range(a.cycles):
        for n in ((a.small, a.large) if c % 2 == 0 else (a.large, a.small)):
            steps = max(100, int(PARTICLE_STEPS / n))
            s = cr.continue_run(states[n], copy, steps, a.threads, cr.TIMING_SETS)
            rates[n].append(s["run"]["particle_steps_per_second"])
        ratios.append(rates[a.small][-1] / rates[a.large][-1])
        print(f"cycle {c + 1}: N = {a.small} {rates[a.small][-1]:.3e}, N = {a.large} "
              f"{rates[a.large][-1]:.3e} particle-steps/s, cost ratio {ratios[-1]:.3f}", flush=True)
    med = statistics.median(ratios)
    print(f"cost per particle-step, N = {a.large} against N = {a.small} (phi {a.phi}, mu {a.mu:g}, "
          f"{a.threads} thread(s)): median {med:.3f}, range {min(ratios):.3f}-{max(ratios):.3f} "
          f"over {a.cycles} cycles")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"small": a.small, "large": a.large, "phi": a.phi, "mu": a.mu, "threads": a.threads,
                       "binary": cr.BIN, "rates": {str(k): v for k, v in rates.items()},
                       "ratios": ratios, "median": med}, f, indent=1)


if __name__ == "__main__":
    main()
