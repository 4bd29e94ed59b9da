// The imposed (far-field) flow U_inf(x) = Gamma (x - x0) = E_inf (x - x0) + Omega_inf x (x - x0).
// Gamma is the velocity gradient, E_inf its symmetric part and Omega_inf the angular
// velocity of the fluid (half the vorticity); x0 is the stagnation point (the origin,
// the centre of the cell, unless a test moves it: in a periodic system any x0 describes
// the same flow up to a uniform translation, and the velocity difference between
// periodic images, Gamma H n, does not depend on it).
#pragma once

#include <string>

#include "core/vec3.hpp"

namespace rheodem {

struct ImposedFlow {
  Mat3 gradient;      // Gamma_ij = d U_i / d x_j
  Mat3 strain_rate;   // E_inf = (Gamma + Gamma^T) / 2
  Vec3 angular_velocity;  // Omega_inf, with (Gamma - Gamma^T)/2 x = Omega_inf x x
  double rate = 0.0;  // the scalar rate g that defines the strain g t
  Vec3 stagnation_point;

  Vec3 velocity(const Vec3& x) const { return gradient * (x - stagnation_point); }

  // abs(E) = sqrt(2 E:E)
  double strain_rate_magnitude() const;

  // Builds E_inf and Omega_inf from a velocity gradient.
  static ImposedFlow from_gradient(const Mat3& gradient, double rate);

  // Simple shear U_x = g y: E_xy = E_yx = g/2, Omega_z = -g/2.
  static ImposedFlow simple_shear(double rate);

  // The paper's extensional flows (table 1): planar diag(-g, g, 0), uniaxial
  // diag(-g/2, -g/2, g), biaxial diag(g, g, -2g).
  static ImposedFlow planar(double rate);
  static ImposedFlow uniaxial(double rate);
  static ImposedFlow biaxial(double rate);
};

}  // namespace rheodem
