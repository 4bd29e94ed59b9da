#!/usr/bin/env bash
# End-to-end through the binary: a run stopped by SIGINT writes a checkpoint and exits
# 130; `--resume` then finishes it with a time series and final state identical, byte
# for byte, to an uninterrupted run. Also: a bad configuration exits 2 naming the file.
set -euo pipefail
bin="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cat > "$work/c.toml" <<'TOML'
[system]
N = 200
phi = 0.55
[contacts]
k_n = 2000.0
[flow]
rate = 0.05
[limits]
enforce = false
[run]
strain = 2.0
window = [1.0, 2.0]
[output]
interval = 0.05
checkpoint_interval = 0.7
TOML
"$bin" run "$work/c.toml" -q -j 1 --set "output.dir=\"$work/full\"" >/dev/null
set +e
"$bin" run "$work/c.toml" -q -j 1 --set "output.dir=\"$work/cut\"" >/dev/null &
pid=$!
# Interrupt once a few rows are written (strain ~0.2 of 2).
for _ in $(seq 1 600); do
  rows=$(wc -l < "$work/cut/timeseries.csv" 2>/dev/null || echo 0)
  [ "$rows" -ge 5 ] && break
  sleep 0.1
done
kill -INT "$pid"
wait "$pid"
status=$?
set -e
if [ "$status" -ne 130 ]; then echo "FAIL: interrupted run exited $status, expected 130"; exit 1; fi
[ -f "$work/cut/checkpoint.bin" ] || { echo "FAIL: no checkpoint after SIGINT"; exit 1; }
"$bin" run "$work/c.toml" -q -j 1 --resume --set "output.dir=\"$work/cut\"" >/dev/null
cmp "$work/full/timeseries.csv" "$work/cut/timeseries.csv" || { echo "FAIL: time series differ"; exit 1; }
cmp "$work/full/checkpoint.bin" "$work/cut/checkpoint.bin" || { echo "FAIL: final states differ"; exit 1; }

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
"$bin" run "$work/p.toml" -q -j 1 --set "output.dir=\"$work/pfull\"" >/dev/null
set +e
"$bin" run "$work/p.toml" -q -j 1 --set "output.dir=\"$work/pcut\"" >/dev/null &
pid=$!
for _ in $(seq 1 600); do
  rows=$(wc -l < "$work/pcut/timeseries.csv" 2>/dev/null || echo 0)
  [ "$rows" -ge 9 ] && break
  sleep 0.1
done
kill -INT "$pid"
wait "$pid"
status=$?
set -e
if [ "$status" -ne 130 ]; then echo "FAIL: interrupted protocol run exited $status, expected 130"; exit 1; fi
"$bin" run "$work/p.toml" -q -j 1 --resume --set "output.dir=\"$work/pcut\"" >/dev/null
cmp "$work/pfull/timeseries.csv" "$work/pcut/timeseries.csv" || { echo "FAIL: protocol time series differ"; exit 1; }
cmp "$work/pfull/checkpoint.bin" "$work/pcut/checkpoint.bin" || { echo "FAIL: protocol final states differ"; exit 1; }
segments=$(cut -d, -f"$(head -1 "$work/pfull/timeseries.csv" | tr ',' '\n' | grep -n '^segment$' | cut -d: -f1)" \
  "$work/pfull/timeseries.csv" | tail -n +2 | sort -u | tr '\n' ' ')
[ "$segments" = "0 1 2 " ] || { echo "FAIL: protocol segments in the time series: $segments"; exit 1; }

printf '[system]\nphi = 0.9\n' > "$work/bad.toml"
set +e
msg="$("$bin" check "$work/bad.toml" 2>&1)"
status=$?
set -e
[ "$status" -eq 2 ] || { echo "FAIL: bad config exited $status, expected 2"; exit 1; }
case "$msg" in *"bad.toml:2: system.phi = 0.9"*) ;; *) echo "FAIL: message was: $msg"; exit 1;; esac
echo "cli interrupt/resume: passed"
