#!/usr/bin/env bash
# Steady shear viscosity for mu = 0, 1 at phi = 0.45 and 0.56 (reduced cost, see the
# .toml), compared with the paper's fits. Usage: validation/shear_viscosity.sh [OUT_DIR]
# Runs resume from their checkpoints if interrupted (rerun the same command).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/results/validation/shear_viscosity}"
"$root/scripts/build" >/dev/null
for phi in 0.45 0.56; do
  for mu in 0 1; do
    dir="$out/phi${phi}_mu${mu}"
    args=(run "$root/validation/shear_viscosity.toml" --set "system.phi=$phi" --set "contacts.mu=$mu"
          --set "output.dir=\"$dir\"")
    if [ -f "$dir/summary.json" ] && grep -q '"stop": "completed"' "$dir/summary.json"; then
      echo "done: $dir"; continue
    fi
    if [ -f "$dir/checkpoint.bin" ]; then args+=(--resume); fi
    "$root/build/rheodem" "${args[@]}"
  done
done
/usr/bin/python3 "$root/validation/compare_shear.py" "$out"
