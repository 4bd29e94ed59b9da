#!/usr/bin/env bash
# The two integrators of the paper preset in the steady state near the frictionless
# divergence: frictionless shear at the paper's parameters (k_n 50,000, rate 0.001,
# eta_f a g / k_n = 1e-9), phi 0.60, N = 1000, seeds 1-3, from one packing per seed, to
# strain 6 with the window 1-6: the inertialess midpoint scheme at 2.5e-4 strain per step
# against velocity-Verlet at St 2.5e-3 and dt = t_c/16; and the inertialess scheme at 1e-3
# (seeds 1-3) and 5e-4 (seed 1), to see how its steady state moves with the step. validation/strain_step.sh compares
# them where runs from one packing still follow each other (strain < 0.5 at this phi);
# this asks whether their steady states agree, where the runs are independent samples.
# Reduced cost: N (1000, not 3000). The runs' first strain units are those of
# validation/strain_step.sh (same configuration and packing). Results in
# results/validation/integrator_steady/ (a run with a checkpoint there is continued);
# validation/integrator_steady_table.py prints the table.
# Usage: validation/integrator_steady.sh [BINARY]
set -uo pipefail  # a failed run must not stop the others: the table shows what finished
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/rheodem}"
out="$root/results/validation/integrator_steady"
strain=6.0
window='[1.0, 6.0]'

run() {  # run NAME SETTINGS...: one run from validation/exact_springs/base.toml at N = 1000
  local name="$1"
  shift
  if grep -qs '"stop": "completed"' "$out/$name/summary.json" \
     && grep -qs "\"final_strain\": $strain" "$out/$name/summary.json"; then return; fi
  mkdir -p "$out/$name"
  local resume=()
  [ -f "$out/$name/checkpoint.bin" ] && resume=(--resume)
  OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 "$bin" run "$root/validation/exact_springs/base.toml" \
    --set system.N=1000 --set flow.type='"shear"' --set system.phi=0.60 "$@" \
    --set run.strain=$strain --set run.window="$window" --set output.dir="\"$out/$name\"" -j 1 -q "${resume[@]}" \
    || echo "integrator_steady: $name failed" >&2
}
od=(--set run.integrator='"overdamped"' --set overdamped.springs='"exact"')
vv=(--set run.integrator='"verlet"' --set run.contact_steps=16.0)

for seed in 1 2 3; do
  run "seed$seed/midpoint_2.5e-4" "${od[@]}" --set overdamped.strain_step=2.5e-4 --set system.seed=$seed &
  run "seed$seed/verlet_tc16" "${vv[@]}" --set system.seed=$seed
  wait
done
for seed in 1 2 3; do
  run "seed$seed/midpoint_1e-3" "${od[@]}" --set overdamped.strain_step=1e-3 --set system.seed=$seed
done &
run "seed1/midpoint_5e-4" "${od[@]}" --set overdamped.strain_step=5e-4 --set system.seed=1
wait
/usr/bin/python3 "$root/validation/integrator_steady_table.py" "$out" | tee "$out/table.md"
