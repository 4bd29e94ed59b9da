#!/usr/bin/env bash
# The inertialess integrator against velocity-Verlet at small Stokes number: steady
# eta/eta_f in shear and uniaxial extension at phi = 0.45 and 0.55, mu = 0 and 1, seeds
# 1 and 2. Reduced cost (validation/overdamped/base.toml): N = 500, rate 0.02, St = 0.01
# for Verlet, stiffness-scaled rate 8.9e-5 (eta_f a g / k_n = 1e-7), strain 3, window 1-3.
# Usage: validation/overdamped.sh [BINARY]   (finished runs are skipped)
set -uo pipefail  # a failed run must not stop the others: sweeps report it, the table shows it
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/rheodem}"
for flow in shear uniaxial; do
  "$bin" sweep "$root/validation/overdamped/overdamped_$flow.toml"
  "$bin" sweep "$root/validation/overdamped/verlet_$flow.toml"
done
/usr/bin/python3 "$root/validation/overdamped_table.py" "$root/results/validation/overdamped" \
  | tee "$root/results/validation/overdamped/table.md"
