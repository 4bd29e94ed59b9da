#include "flow/imposed_flow.hpp"

#include <cmath>

namespace rheodem {

double ImposedFlow::strain_rate_magnitude() const {
  double ee = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ee += strain_rate(i, j) * strain_rate(i, j);
  return std::sqrt(2.0 * ee);
}

ImposedFlow ImposedFlow::from_gradient(const Mat3& gradient, double rate) {
  ImposedFlow f;
  f.gradient = gradient;
  f.strain_rate = symmetric_part(gradient);
  // W = (Gamma - Gamma^T)/2 acts as W x = Omega x x, so Omega_i = -1/2 eps_ijk W_jk.
  const Mat3 w = 0.5 * (gradient - transpose(gradient));
  f.angular_velocity = {w(2, 1), w(0, 2), w(1, 0)};
  f.rate = rate;
  return f;
}

ImposedFlow ImposedFlow::simple_shear(double rate) {
  Mat3 g;
  g(0, 1) = rate;
  return from_gradient(g, rate);
}

}  // namespace rheodem
