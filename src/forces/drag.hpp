// Stokes drag and torque on one sphere relative to the imposed flow (paper eq. 2):
//   F_d = -6 pi eta_f a (U - U_inf(x)),   G_d = -8 pi eta_f a^3 (W - Omega_inf).
#pragma once

#include "core/constants.hpp"
#include "core/vec3.hpp"

namespace rheodem {

struct DragResult {
  Vec3 force;
  Vec3 torque;
};

inline DragResult stokes_drag(double a, double eta_f, const Vec3& U, const Vec3& W,
                              const Vec3& U_inf, const Vec3& Omega_inf) {
  return {-6.0 * kPi * eta_f * a * (U - U_inf), -8.0 * kPi * eta_f * a * a * a * (W - Omega_inf)};
}

}  // namespace rheodem
