#!/usr/bin/env bash
# velocity-Verlet's time step at the paper's parameters (k_n 50,000, rate 0.001, St 2.5e-3):
# the frictional shear runs of validation/exact_springs/verlet_mu1_N1000.toml (N = 1000,
# phi 0.45, mu = 1, strain 2, window 1-2, seeds 1-3; reduced cost in N and strain) at
# dt = t_c/16 against the default t_c/50, run by run from the same packings.
# The paper-size check (N = 3000, the paper preset's frictional shear runs at both steps) is
# in validation/paper/dt_check/ (README there).
# Usage: validation/verlet_dt.sh [BINARY]   (finished runs are skipped; ~55 min on one core)
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/rheodem}"
for kind in verlet_mu1_N1000 verlet_mu1_N1000_tc16; do
  case "$kind" in
    verlet_mu1_N1000) "$bin" sweep "$root/validation/exact_springs/$kind.toml" ;;
    *) "$bin" sweep "$root/validation/verlet_dt/$kind.toml" ;;
  esac
done
/usr/bin/python3 "$root/validation/verlet_dt_table.py" \
  "t_c/50=$root/results/validation/exact_springs/verlet_mu1_N1000" \
  "t_c/16=$root/results/validation/verlet_dt/verlet_mu1_N1000_tc16" \
  | tee "$root/results/validation/verlet_dt/table.md"
