#!/usr/bin/env bash
# Fault injection through the binary: whatever happens to a run (killed at any moment,
# also right after a resume; a file-size limit; a full device; a second process on its
# directory; a damaged checkpoint or a torn time series; a changed configuration) it
# loses nothing, mislabels nothing, and once resumed ends with files identical, byte for
# byte, to an uninterrupted run's. Each case prints what it checked; any difference fails.
set -euo pipefail
bin="$1"
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
cd "$work"
RANDOM=20261219  # the kill moments are random, but the same at every run of the test
fail() { echo "FAIL: $*"; exit 1; }
expect_rc() {  # expected, actual, what
  [ "$2" -eq "$1" ] || fail "$3: exit $2, expected $1"
}
# The shared small run, with rows, frames and checkpoints often enough to be hit.
sed -e 's/^interval = .*/interval = 0.02/' -e 's/^checkpoint_interval = .*/checkpoint_interval = 0.1/' \
  "$here/../data/small_run.toml" > c.toml
printf 'dump_interval = 0.25\n' >> c.toml
run() { "$bin" run c.toml -q -j 1 "$@"; }
bg() { exec "$bin" run c.toml -q -j 1 "$@"; }  # run in the background as `bg ... &`: $! is rheodem
same_as_reference() {  # dir, what [files, default: the series, the checkpoint and the trajectory]
  local dir="$1" what="$2"
  shift 2
  local files=("$@")
  [ ${#files[@]} -gt 0 ] || files=(timeseries.csv checkpoint.bin trajectory.lammpstrj)
  for f in "${files[@]}"; do
    cmp -s "ref/$f" "$dir/$f" || fail "$what: $dir/$f differs from the uninterrupted run's"
  done
}
run --set 'output.dir="ref"' >/dev/null

# 1. SIGKILL at random moments, many times over one run, most of them shortly after a
# resume (within its first output interval); each time the run continues from what is on
# disk (--resume where a checkpoint exists, else a fresh start over the leftovers).
kills=0
for attempt in $(seq 1 40); do
  if [ -f k/checkpoint.bin ]; then mode=--resume; else mode=--overwrite; fi
  set +e
  bg --set 'output.dir="k"' $mode >/dev/null 2>k.err &
  pid=$!
  # Every other kill 0-60 ms after the start (in the packing, the first rows, or right
  # after the resume); the others 0-400 ms, anywhere in the run (1.3 s uninterrupted).
  if [ $((attempt % 2)) -eq 0 ]; then delay=$(( RANDOM % 60 )); else delay=$(( RANDOM % 400 )); fi
  sleep "$(printf '0.%03d' "$delay")"
  kill -KILL "$pid" 2>/dev/null && kills=$((kills + 1))
  wait "$pid" 2>/dev/null
  rc=$?
  set -e
  if [ "$rc" -ne 137 ] && [ "$rc" -ne 0 ]; then cat k.err; fail "killed run: exit $rc"; fi
  [ "$rc" -eq 0 ] && [ -f k/summary.json ] && grep -q '"stop": "completed"' k/summary.json && break
done
[ -f k/checkpoint.bin ] && run --set 'output.dir="k"' --resume >/dev/null 2>k.err || { cat k.err; fail "resume after kills"; }
same_as_reference k "after $kills kills"
echo "kills: $kills SIGKILLs at random moments (half within 60 ms of a start or a resume); final files identical"

# 2. A file-size limit (ulimit -f, in bash's 1024-byte blocks): the failing write is reported with
# the file and exit 4, and a resume without the limit finishes identically.
# 30 blocks: the first checkpoint fails; 100: the second trajectory frame; 60 without
# trajectory: a time-series row.
for limit in 30:0.25 100:0.25 60:0; do
  blocks=${limit%%:*}
  dumps=${limit##*:}
  d="f$blocks"
  set +e
  msg=$(ulimit -f "$blocks"; run --set "output.dir=\"$d\"" --set output.dump_interval=$dumps 2>&1)
  rc=$?
  set -e
  expect_rc 4 "$rc" "file-size limit of $blocks blocks"
  case "$msg" in *"$d/"*": File too large"*) ;; *) fail "limit message: $msg";; esac
  echo "  $blocks blocks: $(echo "$msg" | head -1 | sed 's/.*output error: //')"
  if [ -f "$d/checkpoint.bin" ]; then run --set "output.dir=\"$d\"" --set output.dump_interval=$dumps --resume >/dev/null
  else run --set "output.dir=\"$d\"" --set output.dump_interval=$dumps --overwrite >/dev/null; fi
  if [ "$dumps" = 0 ]; then same_as_reference "$d" "after a file-size limit of $blocks blocks" timeseries.csv
  else same_as_reference "$d" "after a file-size limit of $blocks blocks"; fi
done
set +e
msg=$("$bin" init c.toml -q -o /dev/full 2>&1)
rc=$?
set -e
expect_rc 4 "$rc" "init -o /dev/full"
case "$msg" in *"/dev/full"*"No space left"*) ;; *) fail "/dev/full message: $msg";; esac
echo "write failures: file-size limits hit the series, dumps and checkpoints (exit 4, file named), /dev/full"

# 3. One run per directory: a second process is refused while the first runs; a new run
# refuses a finished run's directory; --overwrite replaces every old output.
bg --set 'output.dir="two"' >/dev/null &
first=$!
for _ in $(seq 1 100); do [ -f two/.lock ] && break; sleep 0.01; done
set +e
msg=$(run --set 'output.dir="two"' 2>&1)
rc=$?
set -e
wait "$first"
expect_rc 5 "$rc" "a second run on a busy directory"
case "$msg" in *"another rheodem process (pid $first)"*) ;; *) fail "busy message: $msg";; esac
same_as_reference two "the run beside which a second was refused"
set +e
msg=$(run --set 'output.dir="two"' 2>&1)
rc=$?
set -e
expect_rc 5 "$rc" "a new run into a finished run's directory"
case "$msg" in *"holds another run's results"*"--overwrite"*) ;; *) fail "finished-directory message: $msg";; esac
run --set 'output.dir="two"' --set output.dump_interval=0 --overwrite >/dev/null
[ ! -e two/trajectory.lammpstrj ] || fail "--overwrite left the old trajectory"
echo "directories: a busy one and a finished one refused (exit 5); --overwrite leaves no stale file"

# 4. A resume that changes nothing: of a finished run (its summary keeps its history), and
# one refused for changed parameters (nothing on disk changes, config.toml included).
snapshot() { (cd ref && md5sum config.toml timeseries.csv summary.json checkpoint.bin trajectory.lammpstrj); }
before=$(snapshot)
out=$(run --set 'output.dir="ref"' --resume 2>&1)
case "$out" in *"already finished"*) ;; *) fail "resume of a finished run said: $out";; esac
set +e
run --set 'output.dir="ref"' --set contacts.k_n=3000.0 --resume >/dev/null 2>&1
rc=$?
set -e
[ "$rc" -ne 0 ] || fail "a resume with another k_n was accepted"
[ "$(snapshot)" = "$before" ] || fail "a resume that did nothing changed the run's files"
# A summary that does not say its run ended (here edited to "interrupted", as one stopped at
# its very last step would be) is completed by a resume of no step, not left as it is.
cp -r ref ended
/usr/bin/python3 - ended/summary.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["run"]["stop"] = s["run"]["sessions"][-1]["stop"] = "interrupted"
json.dump(s, open(sys.argv[1], "w"))
PY
run --set 'output.dir="ended"' --resume >/dev/null
grep -q '"stop": "completed"' ended/summary.json || fail "a resume did not complete an interrupted run's summary"
same_as_reference ended "a summary completed by a resume"
echo "resume: of a finished run and a refused one change no file; an unfinished summary is completed"

# 5. Damaged inputs to a resume: flipped bytes anywhere in a checkpoint are refused; a
# torn last row of the time series is dropped with a message and the run ends identically.
cp -r ref dmg
size=$(stat -c %s dmg/checkpoint.bin)
for offset in 9 100 $((size / 3)) $((size / 2)) $((size - 3)); do
  cp ref/checkpoint.bin dmg/checkpoint.bin
  byte=$(od -An -tu1 -j "$offset" -N1 dmg/checkpoint.bin | tr -d ' ')
  printf "$(printf '\\%03o' $(( (byte + 1) % 256 )))" | dd of=dmg/checkpoint.bin bs=1 seek="$offset" conv=notrunc status=none
  set +e
  msg=$(run --set 'output.dir="dmg"' --set run.strain=2.5 --resume 2>&1)
  rc=$?
  set -e
  [ "$rc" -ne 0 ] || fail "a checkpoint with byte $offset flipped was resumed"
  case "$msg" in *"damaged"*|*"not a rheodem checkpoint"*|*"version"*) ;; *) fail "flipped byte $offset: $msg";; esac
done
set +e
bg --set 'output.dir="torn"' >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 300); do [ -f torn/checkpoint.bin ] && break; sleep 0.01; done
kill -KILL "$pid"
wait "$pid" 2>/dev/null
set -e
printf '99999999,0.123' >> torn/timeseries.csv
msg=$(run --set 'output.dir="torn"' --resume 2>&1)
case "$msg" in *"dropped a torn last row"*) ;; *) fail "torn row message: $msg";; esac
same_as_reference torn "after a torn row"
echo "damage: 5 flipped checkpoint bytes refused; a torn row dropped with a message"

# 6. SIGHUP stops a run like SIGTERM: a checkpoint and exit 130.
bg --set 'output.dir="hup"' >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 300); do [ -f hup/checkpoint.bin ] && break; sleep 0.01; done
kill -HUP "$pid"
set +e
wait "$pid"
rc=$?
set -e
expect_rc 130 "$rc" "SIGHUP"
run --set 'output.dir="hup"' --resume >/dev/null
same_as_reference hup "after SIGHUP"
echo "signals: SIGHUP checkpoints and exits 130"

# 7. Sweeps: a sweep killed with SIGKILL takes its runs with it; run again it resumes them;
# after its base configuration changes, a finished run is refused, not skipped.
sed -e 's/^strain = 2.0/strain = 3.0/' -e 's/^window = .*/window = [1.0, 3.0]/' c.toml > base.toml
cat > s.toml <<'TOML'
base = "base.toml"
output = "sweep"
workers = 2
[grid]
"contacts.mu" = [0.0, 1.0]
TOML
exec_sweep() { exec "$bin" sweep s.toml -q; }
exec_sweep &
sweep=$!
for _ in $(seq 1 300); do [ -f sweep/mu0/checkpoint.bin ] && break; sleep 0.01; done
kill -KILL "$sweep"
wait "$sweep" 2>/dev/null || true
for _ in $(seq 1 100); do pgrep -f "sweep/mu" >/dev/null || break; sleep 0.05; done
if pgrep -f "sweep/mu" >/dev/null; then fail "runs outlived their SIGKILLed sweep"; fi
"$bin" sweep s.toml -q 2>/dev/null || fail "the sweep rerun after a SIGKILL"
grep -q '"stop": "completed"' sweep/mu0/summary.json || fail "sweep run mu0 did not finish"
sed -i 's/^k_n = 2000.0/k_n = 2500.0/' base.toml
set +e
msg=$("$bin" sweep s.toml 2>&1)
rc=$?
set -e
expect_rc 1 "$rc" "a sweep over runs of a changed configuration"
case "$msg" in *"REFUSED mu0"*"another configuration"*) ;; *) fail "changed-base message: $msg";; esac
# A run already working in a sweep run's directory (here started by hand) is detected.
sed -i 's/^k_n = 2500.0/k_n = 2000.0/' base.toml
rm -rf sweep/mu1
exec_hand() { exec "$bin" run base.toml -q -j 1 --set contacts.mu=1.0 --set 'output.dir="sweep/mu1"'; }
exec_hand 2>/dev/null &
hand=$!
for _ in $(seq 1 100); do [ -f sweep/mu1/.lock ] && break; sleep 0.01; done
set +e
msg=$("$bin" sweep s.toml 2>&1)
rc=$?
set -e
kill -INT "$hand"
wait "$hand" 2>/dev/null || true
expect_rc 1 "$rc" "a sweep beside a run in one of its directories"
case "$msg" in *"REFUSED mu1"*"in use by another process (pid $hand)"*) ;; *) fail "busy sweep run message: $msg";; esac
# Hostile grid values: a value that names the parent directory, quotes and backslashes in
# a path. Names stay inside the sweep, values arrive exactly (as data), and nothing
# outside the sweep's directory changes.
cp base.toml base.keep
cat > h.toml <<'TOML'
base = "base.toml"
output = "hostile"
[grid]
"system.initial_state" = ["..", 'q"uo\te']
TOML
dry=$("$bin" sweep h.toml -n)
case "$dry" in *"hostile/.."*) fail "a run directory escapes the sweep: $dry";; esac
set +e
"$bin" sweep h.toml -q 2>/dev/null
rc=$?
set -e
expect_rc 1 "$rc" "a sweep of missing state files"
cmp -s base.toml base.keep || fail "a hostile sweep changed its base configuration"
[ -d hostile/-- ] || fail "the '..' run has no directory of its own: $(ls hostile)"
grep -qF 'q"uo\te: no such state file' hostile/q--uo--te/log.txt || fail "the quoted path did not arrive intact: $(cat hostile/*/log.txt)"
echo "sweeps: children die with a SIGKILLed sweep; a changed base config and a busy run are refused; hostile values stay data"

# 8. A signal during the packing says nothing was saved; a packing that cannot relax is a
# physics failure (exit 3) with its state in failure.chk.
exec_pack() { exec "$bin" run c.toml -j 1 --set system.N=40000 --set 'output.dir="pack"'; }
exec_pack >/dev/null 2>pack.err &
pid=$!
for _ in $(seq 1 500); do grep -q "^placing" pack.err 2>/dev/null && break; sleep 0.01; done
sleep 0.2  # inside the relaxation (several seconds at this N)
kill -INT "$pid"
set +e
wait "$pid"
rc=$?
set -e
expect_rc 130 "$rc" "SIGINT during the packing"
grep -q "while placing the particles; nothing was saved" pack.err || fail "packing signal message: $(cat pack.err)"
[ -z "$(ls pack)" ] || fail "a run stopped in its packing left files: $(ls pack)"
set +e
msg=$(run --set system.N=100 --set system.phi=0.69 --set init.max_iterations=50 --set 'output.dir="jam"' 2>&1)
rc=$?
set -e
expect_rc 3 "$rc" "an initial state with overlaps"
[ -f jam/failure.chk ] || fail "no failure.chk for the initial overlaps"
case "$msg" in *"initial state (packing) fails before the first step"*) ;; *) fail "initial overlap message: $msg";; esac
echo "packing: a signal in it saves nothing and says so; unrelaxable overlaps exit 3 with failure.chk"

# 9. The command line: usage errors exit 2; a directory is not a configuration; check
# refuses what run refuses (here a cell too small for two particles).
set +e
"$bin" run --no-such-option >/dev/null 2>&1
rc=$?
"$bin" check . >/dev/null 2>&1
rc_dir=$?
set -e
expect_rc 2 "$rc" "an unknown option"
expect_rc 2 "$rc_dir" "a directory as the configuration"
"$bin" init c.toml -q -o state.dump >/dev/null
for cmd in check run; do
  set +e
  "$bin" $cmd c.toml -q --set system.N=2 --set 'output.dir="two_particles"' >/dev/null 2>&1
  rc=$?
  # A state file's cube thins below two list ranges in uniaxial extension before strain 2.
  msg=$("$bin" $cmd c.toml -q --set 'system.initial_state="state.dump"' --set 'flow.type="uniaxial"' \
        --set 'output.dir="thin"' 2>&1)
  rc_thin=$?
  set -e
  expect_rc 2 "$rc" "$cmd with N = 2"
  expect_rc 2 "$rc_thin" "$cmd of a state file whose cell thins too far"
  case "$msg" in *"state.dump: its cell"*"gets thinner than"*) ;; *) fail "$cmd thin-cell message: $msg";; esac
done
[ ! -e thin ] || fail "a refused run created its directory"
echo "cli faults: passed"
