#!/usr/bin/env bash
# End-to-end through the binary: a run stopped by SIGINT writes a checkpoint and exits
# 130; `--resume` then finishes it with a time series and final state identical, byte
# for byte, to an uninterrupted run. Also: a bad configuration exits 2 naming the file.
set -euo pipefail
bin="$1"
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp "$here/../data/small_run.toml" "$work/c.toml"
# Runs CONFIG uninterrupted into DIR_full, and again into DIR_cut interrupted by SIGINT once
# ROWS rows are written, then resumes it; the two must agree byte for byte.
interrupt_and_resume() {  # config, name, rows
  local config="$1" name="$2" rows_wanted="$3"
  "$bin" run "$config" -q -j 1 --set "output.dir=\"$work/${name}_full\"" >/dev/null
  set +e
  "$bin" run "$config" -q -j 1 --set "output.dir=\"$work/${name}_cut\"" >/dev/null &
  local pid=$!
  for _ in $(seq 1 600); do
    rows=$(wc -l < "$work/${name}_cut/timeseries.csv" 2>/dev/null || echo 0)
    [ "$rows" -ge "$rows_wanted" ] && break
    sleep 0.1
  done
  kill -INT "$pid"
  wait "$pid"
  local status=$?
  set -e
  if [ "$status" -ne 130 ]; then echo "FAIL: interrupted $name run exited $status, expected 130"; exit 1; fi
  [ -f "$work/${name}_cut/checkpoint.bin" ] || { echo "FAIL: no checkpoint after SIGINT ($name)"; exit 1; }
  "$bin" run "$config" -q -j 1 --resume --set "output.dir=\"$work/${name}_cut\"" >/dev/null
  cmp "$work/${name}_full/timeseries.csv" "$work/${name}_cut/timeseries.csv" || { echo "FAIL: $name time series differ"; exit 1; }
  cmp "$work/${name}_full/checkpoint.bin" "$work/${name}_cut/checkpoint.bin" || { echo "FAIL: $name final states differ"; exit 1; }
}
# Interrupt once a few rows are written (strain ~0.2 of 2).
interrupt_and_resume "$work/c.toml" flow 5

# The same with the inertialess integrator (its solver restarts from the checkpoint's
# state alone).
sed -e 's/^strain = 2.0/strain = 0.6/' -e 's/^window = .*/window = [0.3, 0.6]/' \
  -e 's/^checkpoint_interval = .*/checkpoint_interval = 0.25/' "$work/c.toml" > "$work/o.toml"
printf '[overdamped]\nscheme = "midpoint"\n' >> "$work/o.toml"
sed -i 's/^\[run\]/[run]\nintegrator = "overdamped"/' "$work/o.toml"
interrupt_and_resume "$work/o.toml" overdamped 5

# The same through a protocol (steady shear, an oscillation, steady extension): the
# interruption falls inside one of the segments; the resumed run must still be identical.
sed -e '/^strain = 2.0/d' -e 's/^window = .*/window = [0.3, 0.9]/' "$work/c.toml" > "$work/p.toml"
cat >> "$work/p.toml" <<'TOML'
[[protocol]]
flow = "shear"
strain = 0.3
[[protocol]]
flow = "shear"
amplitude = 0.05
frequency = 1.0
cycles = 1
[[protocol]]
flow = "uniaxial"
strain = 0.3
TOML
interrupt_and_resume "$work/p.toml" protocol 9
series="$work/protocol_full/timeseries.csv"
segments=$(cut -d, -f"$(head -1 "$series" | tr ',' '\n' | grep -n '^segment$' | cut -d: -f1)" "$series" |
  tail -n +2 | sort -u | tr '\n' ' ')
[ "$segments" = "0 1 2 " ] || { echo "FAIL: protocol segments in the time series: $segments"; exit 1; }

printf '[system]\nphi = 0.9\n' > "$work/bad.toml"
set +e
msg="$("$bin" check "$work/bad.toml" 2>&1)"
status=$?
set -e
[ "$status" -eq 2 ] || { echo "FAIL: bad config exited $status, expected 2"; exit 1; }
case "$msg" in *"bad.toml:2: system.phi = 0.9"*) ;; *) echo "FAIL: message was: $msg"; exit 1;; esac
echo "cli interrupt/resume: passed"
