#!/usr/bin/env bash
# Bounded (the paper's deforming cells) against unbounded (Kraynik-Reinelt) extensional
# cells: planar (classic Kraynik-Reinelt) and uniaxial (generalised), phi = 0.45 and 0.55,
# mu = 0 and 1, seeds 1 and 2. Reduced cost (validation/unbounded_extension/base.toml):
# N = 500, rate 0.02, St = 0.05, stiffness-scaled rate 8.9e-5, dt = t_c/25. Bounded runs
# reach strain 3 (their box limit at this N); unbounded runs go to strain 20. The table
# compares the steady viscosities over the common window 1-3 and reports the unbounded
# averages over their whole windows with block-averaged standard errors.
# Usage: validation/unbounded_extension.sh [BINARY]   (finished runs are skipped)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/rheodem}"
for flow in uniaxial planar; do
  "$bin" sweep "$root/validation/unbounded_extension/bounded_$flow.toml"
  "$bin" sweep "$root/validation/unbounded_extension/unbounded_$flow.toml"
done
# The finite-size check of the thin bounded planar cell (validation/unbounded_extension_results.md).
"$bin" sweep "$root/validation/unbounded_extension/bounded_planar_N2000.toml"
# The table; validation/unbounded_extension_results.md holds it with its reading.
/usr/bin/python3 "$root/validation/unbounded_extension_table.py" "$root/results/validation/unbounded_extension" \
  | tee "$root/results/validation/unbounded_extension/table.md"
