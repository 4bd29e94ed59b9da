#!/usr/bin/env bash
# How the steady shear viscosity depends on the time step (contact time / dt), the
# Stokes number St and the stiffness-scaled rate rate_hat, one at a time, against the
# seed-to-seed spread of the reference setting.
#
# Reduced cost: N = 1000, phi = 0.50, mu = 1, simple shear at rate 0.02, strain 3,
# window 1-3. Reference: k_n = 50,000, density 1 (St = 0.05, rate_hat = 8.9e-5),
# automatic dt = t_c / 50 (1.44e-4). Each variation changes one thing:
#   dt:        run.contact_steps = 12.5 (dt capped by 0.5 t_damp), 25, 100
#   St:        density 0.5 and 2 with k_n scaled alike (rate_hat and dt unchanged)
#   rate_hat:  k_n = 12,500 and 200,000 (St unchanged; dt follows t_c / 50)
#   seeds:     2 and 3 at the reference
# Usage: validation/dt_study.sh [OUT_DIR] [PARALLEL_RUNS]   (~15 min on 2 cores)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/build/dt-study}"
jobs="${2:-2}"
bin="$root/build/rheodem"
mkdir -p "$out"
cat > "$out/base.toml" <<'TOML'
[system]
N = 1000
phi = 0.50
seed = 1
[contacts]
mu = 1.0
[flow]
type = "shear"
rate = 0.02
[run]
strain = 3.0
window = [1.0, 3.0]
[output]
interval = 0.01
dump_interval = 0
checkpoint_interval = 0.5
TOML
cat > "$out/runs.txt" <<'RUNS'
reference
seed2 system.seed=2
seed3 system.seed=3
steps12.5 run.contact_steps=12.5
steps25 run.contact_steps=25.0
steps100 run.contact_steps=100.0
St0.025 system.density=0.5 contacts.k_n=25000.0
St0.1 system.density=2.0 contacts.k_n=100000.0
ratehat1.8e-4 contacts.k_n=12500.0
ratehat4.5e-5 contacts.k_n=200000.0
RUNS
run_one() {
  name="$1"; shift
  args=()
  for kv in "$@"; do args+=(--set "$kv"); done
  dir="$out/$name"
  resume=()
  [ -f "$dir/checkpoint.bin" ] && resume=(--resume)
  if [ -f "$dir/summary.json" ] && grep -q '"stop": "completed"' "$dir/summary.json"; then return 0; fi
  "$bin" run "$out/base.toml" -q -j 1 --set "output.dir=\"$dir\"" "${args[@]}" "${resume[@]}" > "$dir.log" 2>&1 \
    || echo "run $name failed: see $dir.log" >&2
}
export -f run_one
export out bin
xargs -P "$jobs" -L 1 bash -c 'run_one "$@"' _ < "$out/runs.txt"
/usr/bin/python3 "$root/validation/dt_study_table.py" "$out"
