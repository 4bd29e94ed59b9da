// Screened electrostatic repulsion (optional; not in the paper's model, off by default):
// the double-layer repulsion of the shear-thickening models of Mari, Seto, Morris and Denn
// (J. Rheol. 58, 1693 (2014)). On particle 1, with n from 2 to 1 and h the gap,
//   F1 = F0 exp(-h / lambda_D) n     for 0 <= h <= h_cut,
//   F1 = F0 n                        in contact (h < 0: the surfaces' layers are pressed
//                                     together; the contact law carries any further load),
// and nothing beyond h_cut (where the force has fallen to F0 exp(-h_cut / lambda_D)).
// A central force of the positions alone: no torques, no history. Velocity-Verlet takes it
// explicitly (its stiffness F0 / lambda_D enters the time step's bound, derived.cpp); the
// inertialess step evaluates it at the step's end with the contacts (the non-hydrodynamic
// forces) and enters its stiffness into the Newton matrix (repulsion_stiffness).
#pragma once

#include <cmath>

#include "forces/pair_kinematics.hpp"

namespace rheodem {

struct RepulsionParams {
  double f0 = 0.0;            // F0, the force at contact [force]
  double debye_length = 0.0;  // lambda_D [length]
  double h_cut = 0.0;         // the largest gap it acts at [length]
};

inline bool repulsion_acts(double gap, const RepulsionParams& p) { return gap <= p.h_cut; }

// |F1| at a gap (h < 0: F0).
inline double repulsion_magnitude(double gap, const RepulsionParams& p) {
  return gap > 0.0 ? p.f0 * std::exp(-gap / p.debye_length) : p.f0;
}

// The force on particle 1 of a pair at a gap with normal n (torques are zero).
inline Vec3 repulsion_force(const Vec3& n, double gap, const RepulsionParams& p) {
  return repulsion_magnitude(gap, p) * n;
}

// -d|F1|/dh, the pair's normal stiffness: F0 exp(-h / lambda_D) / lambda_D in range, 0 in
// contact (the force is constant there) and beyond h_cut.
inline double repulsion_stiffness(double gap, const RepulsionParams& p) {
  return gap > 0.0 && gap <= p.h_cut ? repulsion_magnitude(gap, p) / p.debye_length : 0.0;
}

// The largest stiffness any pair has (at h -> 0+): what bounds an explicit time step.
inline double repulsion_max_stiffness(const RepulsionParams& p) { return p.f0 / p.debye_length; }

}  // namespace rheodem
