// The imposed (far-field) flow U_inf(x) = Gamma x = E_inf x + Omega_inf x x.
// Gamma is the velocity gradient, E_inf its symmetric part and Omega_inf the
// angular velocity of the fluid (half the vorticity).
#pragma once

#include <string>

#include "core/vec3.hpp"

namespace rheodem {

struct ImposedFlow {
  Mat3 gradient;      // Gamma_ij = d U_i / d x_j
  Mat3 strain_rate;   // E_inf = (Gamma + Gamma^T) / 2
  Vec3 angular_velocity;  // Omega_inf, with (Gamma - Gamma^T)/2 x = Omega_inf x x
  double rate = 0.0;  // the scalar rate g that defines the strain g t

  Vec3 velocity(const Vec3& x) const { return gradient * x; }

  // abs(E) = sqrt(2 E:E)
  double strain_rate_magnitude() const;

  // Builds E_inf and Omega_inf from a velocity gradient.
  static ImposedFlow from_gradient(const Mat3& gradient, double rate);

  // Simple shear U_x = g y: E_xy = E_yx = g/2, Omega_z = -g/2.
  static ImposedFlow simple_shear(double rate);
};

}  // namespace rheodem
