#!/usr/bin/env bash
# Particle-steps per second in steady shear, on 1 and 2 threads.
# Usage: bench/throughput.sh RUN_DIR [EXTRA_STRAIN]
# RUN_DIR is a completed run (e.g. from validation/shear_viscosity.sh): its final
# checkpoint is continued for EXTRA_STRAIN (default 0.05) on copies, so the timing is
# taken with the steady contact network, not during start-up. Appends a JSON line to
# bench/history.jsonl and prints it.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
run="$1"
extra="${2:-0.05}"
bin="$root/build/rheodem"
strain=$(/usr/bin/python3 -c "import json;print(json.load(open('$run/summary.json'))['run']['final_strain'])")
target=$(/usr/bin/python3 -c "print($strain + $extra)")
results=()
for threads in 1 2; do
  tmp="$(mktemp -d)"
  cp "$run/config.toml" "$run/checkpoint.bin" "$run/timeseries.csv" "$tmp/"
  "$bin" run "$tmp/config.toml" --resume -q -j "$threads" --set "output.dir=\"$tmp\"" \
    --set "run.strain=$target" --set "output.dump_interval=0" >/dev/null
  results+=("$(/usr/bin/python3 -c "import json;r=json.load(open('$tmp/summary.json'))['run'];print(r['particle_steps_per_second'])")")
  rm -rf "$tmp"
done
line=$(/usr/bin/python3 - "$run" "${results[0]}" "${results[1]}" <<'PY'
import json, platform, subprocess, sys, datetime
run, one, two = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
s = json.load(open(run + "/summary.json"))
p = s["parameters"]
cpu = "unknown"
try:
    for l in open("/proc/cpuinfo"):
        if l.startswith("model name"):
            cpu = l.split(":", 1)[1].strip(); break
except OSError:
    pass
rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
print(json.dumps({"date": datetime.date.today().isoformat(), "revision": rev, "cpu": cpu,
                  "N": p["N"], "phi": p["phi"], "mu": p["mu"], "rate": p["rate"], "k_n": p["k_n"],
                  "steady_from_strain": s["run"]["final_strain"],
                  "particle_steps_per_s_1_thread": one, "particle_steps_per_s_2_threads": two,
                  "speedup_2_threads": two / one}))
PY
)
echo "$line" | tee -a "$root/bench/history.jsonl"
