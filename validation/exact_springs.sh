#!/usr/bin/env bash
# The exact implicit springs against velocity-Verlet at the paper's parameters (k_n 50,000,
# rate 0.001: eta_f a g / k_n = 1e-9; Verlet at St = 2.5e-3), and the linearised springs
# beside them: steady eta/eta_f in shear and uniaxial extension, phi = 0.45, mu = 0, seeds 1-3. Reduced cost
# (validation/exact_springs/base.toml): N = 500, strain 2, window 1-2. Then uniaxial extension in the
# generalised Kraynik-Reinelt cell, biaxial extension in it (both integrators), Verlet at St 1e-3 in
# shear, shear at N = 1000, phi = 0.55, and uniaxial extension at N = 1000 in the generalised
# Kraynik-Reinelt cell (both integrators), shear with friction (mu = 1) at N = 1000 (both), and
# shear at N = 1000, phi = 0.57 (both; Verlet at dt = t_c/16, checked against t_c/50 at 0.55, and
# at St 1e-3 too).
# Usage: validation/exact_springs.sh [BINARY]   (finished runs are skipped)
set -uo pipefail  # a failed run must not stop the others: sweeps report it, the table shows it
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/rheodem}"
for kind in exact linearised verlet exact_uniaxial linearised_uniaxial verlet_uniaxial \
            exact_uniaxial_gkr exact_biaxial verlet_biaxial verlet_st1e-3 exact_N1000_phi0.55 verlet_N1000_phi0.55 \
            exact_uniaxial_N1000 verlet_uniaxial_N1000 exact_mu1_N1000 verlet_mu1_N1000 \
            verlet_tc16_N1000_phi0.55 exact_N1000_phi0.57 verlet_tc16_N1000_phi0.57 \
            verlet_st1e-3_tc16_N1000_phi0.57; do
  "$bin" sweep "$root/validation/exact_springs/$kind.toml"
done
/usr/bin/python3 "$root/validation/exact_springs_table.py" "$root/results/validation/exact_springs" \
  | tee "$root/results/validation/exact_springs/table.md"
