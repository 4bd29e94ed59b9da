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
  id.push_back(int(id.size()));
}

namespace {
template <class T>
void reorder(std::vector<T>& v, const std::vector<int>& order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
}  // namespace

void Particles::permute(const std::vector<int>& order) {
  reorder(position, order);
  reorder(velocity, order);
  reorder(angular_velocity, order);
  reorder(force, order);
  reorder(torque, order);
  reorder(radius, order);
  reorder(mass, order);
  reorder(inertia, order);
  reorder(type, order);
  reorder(id, order);
}

std::vector<int> Particles::index_of_id() const {
  std::vector<int> index(id.size());
  for (std::size_t k = 0; k < id.size(); ++k) index[id[k]] = int(k);
  return index;
}

Particles in_id_order(const Particles& p) {
  Particles out = p;
  out.permute(p.index_of_id());
  return out;
}

bool consistent(const Particles& p) {
  const std::size_t n = p.position.size();
  if (p.velocity.size() != n || p.angular_velocity.size() != n || p.force.size() != n ||
      p.torque.size() != n || p.radius.size() != n || p.mass.size() != n ||
      p.inertia.size() != n || p.type.size() != n || p.id.size() != n)
    return false;
  std::vector<char> seen(n, 0);
  for (int k : p.id) {
    if (k < 0 || std::size_t(k) >= n || seen[k]) return false;
    seen[k] = 1;
  }
  return true;
}

double solid_volume(const Particles& p) {
  double v = 0.0;
  for (double r : p.radius) v += 4.0 / 3.0 * kPi * r * r * r;
  return v;
}

}  // namespace rheodem
