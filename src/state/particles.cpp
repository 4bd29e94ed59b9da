#include "state/particles.hpp"

#include "core/constants.hpp"

namespace rheodem {

void Particles::add(const Vec3& x, double r, int species, double density) {
  const double m = density * 4.0 / 3.0 * kPi * r * r * r;
  position.push_back(x);
  velocity.push_back({});
  angular_velocity.push_back({});
  force.push_back({});
  torque.push_back({});
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);
  type.push_back(species);
}

double solid_volume(const Particles& p) {
  double v = 0.0;
  for (double r : p.radius) v += 4.0 / 3.0 * kPi * r * r * r;
  return v;
}

}  // namespace rheodem
