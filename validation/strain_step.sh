#!/usr/bin/env bash
# The inertialess integrator's strain per step near jamming: frictionless shear at the
# paper's parameters (k_n 50,000, rate 0.001, eta_f a g / k_n = 1e-9), N = 1000, from one
# packing per seed, at phi 0.57 (seeds 1-3; its default-step and Verlet runs are
# validation/exact_springs.sh's), 0.60 (seeds 1-3) and 0.63 (seed 1): the midpoint scheme at 1e-3 (the
# default), 5e-4 and 2.5e-4 strain per step, at 0.60 also the Euler scheme and a tighter
# overdamped.max_displacement, against velocity-Verlet at St 2.5e-3 and dt = t_c/16 (at 0.63
# also at t_c/50 and at St 1e-3); and uniaxial extension at 0.58 (generalised
# Kraynik-Reinelt cell, strain 0.4); and, with friction, uniaxial extension at 0.45 (seeds 1-3,
# strain 0.3).
# Reduced cost: N (1000, not 3000) and strain (2, window 1-2; 1 for Verlet at 0.63, 0.5 for
# the max_displacement run): the comparison is made over the strain where the runs from one
# packing follow each other (validation/strain_step_table.py). Results in
# results/validation/strain_step/; finished runs are skipped.
# Usage: validation/strain_step.sh [BINARY]
set -uo pipefail  # a failed run must not stop the others: the table shows what finished
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/rheodem}"
out="$root/results/validation/strain_step"

run() {  # run NAME SETTINGS...: one run from validation/exact_springs/base.toml at N = 1000
  local name="$1"
  shift
  if grep -qs '"stop": "completed"' "$out/$name/summary.json"; then return; fi
  mkdir -p "$out/$name"
  OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 "$bin" run "$root/validation/exact_springs/base.toml" \
    --set system.N=1000 --set flow.type='"shear"' "$@" --set output.dir="\"$out/$name\"" -j 1 -q \
    || echo "strain_step: $name failed" >&2
}
od=(--set run.integrator='"overdamped"' --set overdamped.springs='"exact"')
vv=(--set run.integrator='"verlet"' --set run.contact_steps=16.0)

for seed in 1 2 3; do
  for step in 5e-4 2.5e-4; do
    run "phi0.57/seed$seed/midpoint_$step" "${od[@]}" --set system.phi=0.57 --set system.seed=$seed \
      --set overdamped.strain_step=$step
  done
done
for step in 1e-3 5e-4 2.5e-4; do
  run "phi0.60/seed1/midpoint_$step" "${od[@]}" --set system.phi=0.60 --set system.seed=1 --set overdamped.strain_step=$step
done
for step in 1e-3 5e-4 2.5e-4; do
  run "phi0.63/seed1/midpoint_$step" "${od[@]}" --set system.phi=0.63 --set system.seed=1 --set overdamped.strain_step=$step
done
for seed in 2 3; do  # (strain 1: the runs part by 0.5)
  short=(--set system.phi=0.60 --set system.seed=$seed --set run.strain=1.0 --set run.window='[0.5, 1.0]')
  for step in 1e-3 2.5e-4; do
    run "phi0.60/seed$seed/midpoint_$step" "${od[@]}" "${short[@]}" --set overdamped.strain_step=$step
  done
  run "phi0.60/seed$seed/verlet_tc16" "${vv[@]}" "${short[@]}"
done
for step in 1e-3 5e-4; do
  run "phi0.60/seed1/euler_$step" "${od[@]}" --set system.phi=0.60 --set system.seed=1 \
    --set overdamped.scheme='"euler"' --set overdamped.strain_step=$step
done
run "phi0.60/seed1/midpoint_1e-3_md0.0025" "${od[@]}" --set system.phi=0.60 --set system.seed=1 \
  --set overdamped.max_displacement=0.0025 --set run.strain=0.5 --set run.window='[0.25, 0.5]'
run "phi0.60/seed1/verlet_tc16" "${vv[@]}" --set system.phi=0.60 --set system.seed=1
run "phi0.63/seed1/verlet_tc16" "${vv[@]}" --set system.phi=0.63 --set system.seed=1 \
  --set run.strain=1.0 --set run.window='[0.5, 1.0]'
short=(--set system.phi=0.63 --set system.seed=1 --set run.strain=0.2 --set run.window='[0.1, 0.2]')
run "phi0.63/seed1/verlet_tc50" --set run.integrator='"verlet"' --set run.contact_steps=50.0 "${short[@]}"
run "phi0.63/seed1/verlet_st1e-3_tc16" "${vv[@]}" --set system.density=0.4 "${short[@]}"
uni=(--set flow.type='"uniaxial"' --set flow.boundaries='"generalised-kraynik-reinelt"' --set system.phi=0.58
     --set system.seed=1 --set run.strain=0.4 --set run.window='[0.2, 0.4]')
for step in 1e-3 2.5e-4; do
  run "uniaxial_phi0.58/seed1/midpoint_$step" "${od[@]}" "${uni[@]}" --set overdamped.strain_step=$step
done
run "uniaxial_phi0.58/seed1/verlet_tc16" "${vv[@]}" "${uni[@]}"
# With friction (mu = 1, the default sub-steps of 6.25e-5), uniaxial extension at phi 0.45,
# seeds 1-3, strain 0.3 (item 5 of the inertialess integrator's issue: uniaxial with friction).
for seed in 1 2 3; do
  fric=(--set contacts.mu=1.0 --set flow.type='"uniaxial"' --set flow.boundaries='"generalised-kraynik-reinelt"'
        --set system.seed=$seed --set run.strain=0.3 --set run.window='[0.1, 0.3]')
  run "uniaxial_mu1_phi0.45/seed$seed/midpoint_1e-3" "${od[@]}" "${fric[@]}"
  run "uniaxial_mu1_phi0.45/seed$seed/verlet_tc16" "${vv[@]}" "${fric[@]}"
done

/usr/bin/python3 "$root/validation/strain_step_table.py" "$out" "$root/validation/exact_springs/runs" \
  | tee "$out/table.md"
