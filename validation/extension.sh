#!/usr/bin/env bash
# Steady viscosity and Trouton's ratio in planar, uniaxial and biaxial extension at
# phi = 0.45, mu = 1 (reduced cost as validation/shear_viscosity.toml: rate 0.02, St = 0.05,
# stiffness-scaled rate 8.9e-5), N = 1200, the smallest N whose auto-shaped cells stay
# 2 list ranges wide to strain 4.5 in uniaxial and planar extension. Biaxial starts from
# the final uniaxial state (as in the paper) and ends at its box limit.
# Usage: validation/extension.sh [OUT_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/results/validation/extension}"
bin="$root/build/rheodem"
common=(--set system.N=1200 --set system.phi=0.45 --set contacts.mu=1)
run() {  # name, extra args...
  local name="$1"; shift
  local dir="$out/$name"
  if [ -f "$dir/summary.json" ] && grep -q '"stop": "completed\|"stop": "ended at the box limit' "$dir/summary.json"; then
    echo "done: $dir"; return
  fi
  local resume=()
  [ -f "$dir/checkpoint.bin" ] && resume=(--resume)
  "$bin" run "$root/validation/shear_viscosity.toml" "${common[@]}" "$@" --set "output.dir=\"$dir\"" "${resume[@]}"
}
run shear --set flow.type=shear
run uniaxial --set flow.type=uniaxial
run planar --set flow.type=planar
run biaxial --set flow.type=biaxial --set "system.initial_state=\"$out/uniaxial/checkpoint.bin\"" \
  --set run.end_at_box_limit=true
for flow in uniaxial planar biaxial; do
  /usr/bin/python3 "$root/python/trouton.py" "$out/shear" "$out/$flow"
done
