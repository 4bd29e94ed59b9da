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

namespace {
ImposedFlow diagonal(double rate, double ex, double ey, double ez) {
  Mat3 g;
  g(0, 0) = ex * rate;
  g(1, 1) = ey * rate;
  g(2, 2) = ez * rate;
  return ImposedFlow::from_gradient(g, rate);
}
}  // namespace

ImposedFlow ImposedFlow::planar(double rate) { return diagonal(rate, -1.0, 1.0, 0.0); }
ImposedFlow ImposedFlow::uniaxial(double rate) { return diagonal(rate, -0.5, -0.5, 1.0); }
ImposedFlow ImposedFlow::biaxial(double rate) { return diagonal(rate, 1.0, 1.0, -2.0); }

}  // namespace rheodem
