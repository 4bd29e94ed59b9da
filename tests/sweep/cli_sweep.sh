#!/usr/bin/env bash
# `rheodem sweep` end to end on tiny systems: expansion into named run directories,
# parallel workers, a biaxial run chained from its uniaxial run, the results and
# ensemble tables, skipping finished runs, resuming runs whose strain was extended,
# an ETA from the earlier sessions of a resumed sweep, and failure isolation (a run
# that fails does not stop the others).
set -euo pipefail
bin="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cat > "$work/base.toml" <<'TOML'
[system]
N = 100
phi = 0.45
[contacts]
k_n = 2000.0
[flow]
rate = 0.05
[limits]
enforce = false
[run]
window = [0.0, 0.02]
[output]
interval = 0.001
TOML
cat > "$work/sweep.toml" <<'TOML'
base = "base.toml"
output = "out"
workers = 2
chain_biaxial = true
[fixed]
"run.strain" = 0.02
[grid]
"contacts.mu" = [0.0, 1.0]
"flow.type" = ["uniaxial", "biaxial"]
TOML

"$bin" sweep "$work/sweep.toml" -n | grep -q "mu1_biaxial .* (starts from mu1_uniaxial)" || fail "dry run does not show the chain"
"$bin" sweep "$work/sweep.toml" 2> "$work/log1" || { cat "$work/log1"; fail "sweep failed"; }
for r in mu0_uniaxial mu0_biaxial mu1_uniaxial mu1_biaxial; do
  grep -q '"stop": "completed"' "$work/out/$r/summary.json" || fail "$r did not complete"
done
grep -q 'mu1_uniaxial/checkpoint.bin' "$work/out/mu1_biaxial/summary.json" || fail "biaxial did not start from uniaxial"
grep -q "4 done, 0 running, 0 failed, 0 to go of 4" "$work/log1" || fail "progress does not count the runs"
[ "$(wc -l < "$work/out/results.csv")" -eq 5 ] || fail "results.csv should hold 4 rows"
head -1 "$work/out/results.csv" | grep -q "contacts.mu,flow.type" || fail "results.csv lacks the grid columns"
head -1 "$work/out/results.csv" | grep -q "eta_rel,eta_rel_sem" || fail "results.csv lacks steady means with errors"
head -1 "$work/out/results.csv" | grep -q "I_v_prime" || fail "results.csv lacks I_v'"

# A second sweep skips every finished run.
before=$(stat -c %Y "$work/out/mu0_shear/summary.json" 2>/dev/null || stat -c %Y "$work/out/mu0_uniaxial/summary.json")
sleep 1
"$bin" sweep "$work/sweep.toml" 2> "$work/log2"
grep -q "started" "$work/log2" && fail "a finished run was started again"
[ "$(stat -c %Y "$work/out/mu0_uniaxial/summary.json")" = "$before" ] || fail "a finished run was rewritten"
grep -q '"state": "skipped' "$work/out/sweep_status.json" || fail "status does not say skipped"

# Extending the strain resumes every run from its checkpoint.
sed -i 's/"run.strain" = 0.02/"run.strain" = 0.03/' "$work/sweep.toml"
"$bin" sweep "$work/sweep.toml" 2> "$work/log3" || { cat "$work/log3"; fail "resumed sweep failed"; }
grep -q -- "--resume" "$work/out/mu1_uniaxial/log.txt" || fail "the run was not resumed"
grep -q '"final_strain": 0.03' "$work/out/mu1_uniaxial/summary.json" || fail "resumed run did not reach 0.03"
# Its first progress line already has an ETA, from the earlier sessions' throughput.
grep -m1 "started" "$work/log3" | grep -q "| ETA [0-9].* at verlet [0-9.e+]* particle-steps/s per worker" ||
  fail "a resumed sweep has no ETA from its runs' earlier sessions: $(grep -m1 started "$work/log3")"

# Failure isolation and ensembles: runs with an impossible overlap limit fail at their
# first step; the others finish, and the two seeds of the good setting form an ensemble.
cat > "$work/bad.toml" <<'TOML'
base = "base.toml"
output = "bad"
workers = 1
[fixed]
"run.strain" = 0.01
"flow.type" = "shear"
[grid]
"run.max_overlap" = [1e-12, 0.5]
"system.seed" = [1, 2]
TOML
set +e
"$bin" sweep "$work/bad.toml" 2> "$work/log4"
code=$?
set -e
[ "$code" -eq 1 ] || { cat "$work/log4"; fail "a sweep with failed runs should exit 1, got $code"; }
grep -q "2 done, 0 running, 2 failed" "$work/log4" || { cat "$work/log4"; fail "failures not isolated"; }
grep -q "FAILED max_overlap1e-12_seed1" "$work/log4" || fail "the failed run is not named"
[ "$(wc -l < "$work/bad/results.csv")" -eq 3 ] || fail "results.csv should hold the 2 good runs"
[ "$(wc -l < "$work/bad/ensemble.csv")" -eq 2 ] || fail "ensemble.csv: one row per setting with finished runs"
grep -q "^0.5,2," "$work/bad/ensemble.csv" || fail "the good setting should average 2 seeds"
# Under mpirun (Open MPI's environment variables) each rank takes its share of the runs:
# two "ranks" started by hand split the 4 runs, and together finish all of them.
sed -i 's/output = "bad"/output = "ranks"/; s/1e-12, 0.5/0.5, 0.4/' "$work/bad.toml"
OMPI_COMM_WORLD_RANK=0 OMPI_COMM_WORLD_SIZE=2 "$bin" sweep "$work/bad.toml" 2> "$work/log5" &
OMPI_COMM_WORLD_RANK=1 OMPI_COMM_WORLD_SIZE=2 "$bin" sweep "$work/bad.toml" 2> "$work/log6" ||
  { cat "$work/log6"; fail "rank 1 failed"; }
wait $! || { cat "$work/log5"; fail "rank 0 failed"; }
grep -q "of 2 (rank 0 of 2)" "$work/log5" || { cat "$work/log5"; fail "rank 0 did not take half the runs"; }
grep -q "of 2 (rank 1 of 2)" "$work/log6" || { cat "$work/log6"; fail "rank 1 did not take half the runs"; }
[ -f "$work/ranks/sweep_status.rank0.json" ] && [ -f "$work/ranks/sweep_status.rank1.json" ] || fail "per-rank status files"
n=$(ls "$work"/ranks/*/summary.json | wc -l)
[ "$n" -eq 4 ] || fail "the ranks together should finish 4 runs, found $n"
echo "cli_sweep: ok"
