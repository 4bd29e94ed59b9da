#!/usr/bin/env bash
# The overdamped integrator's settings: steady shear eta/eta_f at phi = 0.45, mu = 1 against
# the scheme and strain per step (midpoint and Euler, 4e-3 ... 1e-3) and against the contact stiffness (k_n = 5e3 ... 5e5,
# eta_f a g / k_n = 1e-6 ... 1e-8), seeds 1 and 2; N = 500, rate 0.02, eta_f = 0.5, strain 3,
# window 1-3 (validation/overdamped/base.toml). The table prints each point's mean over
# seeds with its seed error and its relative difference from the reference point.
# Usage: validation/overdamped_settings.sh [BINARY]   (finished runs are skipped)
set -uo pipefail  # a failed run must not stop the others: sweeps report it, the table shows it
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/rheodem}"
"$bin" sweep "$root/validation/overdamped/strain_step.toml"
"$bin" sweep "$root/validation/overdamped/stiffness.toml"
/usr/bin/python3 "$root/validation/overdamped_settings_table.py" "$root/results/validation/overdamped" \
  | tee "$root/results/validation/overdamped/settings_table.md"
