#include "overdamped/coulomb_caps.hpp"

#include "overdamped/contact_resistance.hpp"

namespace rheodem {

GrownSpring grown_spring(const Vec3& u0, const Vec3& slip, const Vec3& n, double dt, double delta,
                         const ContactParams& params) {
  GrownSpring g;
  g.spring = u0 + dt * (slip - dot(slip, n) * n);
  const double limit = params.mu * params.k_n * delta, ft = params.k_t * norm(g.spring);
  if (ft > limit) {
    g.spring = (limit / ft) * g.spring;
    g.limited = true;
  }
  return g;
}

CoulombCaps update_coulomb_caps(const Box& box, const ImposedFlow& flow, const PairList& list,
                                const ContactHistory& history, double dt, const ContactParams& params,
                                std::vector<std::uint8_t>& capped, std::vector<Vec3>& applied, Particles& p) {
  CoulombCaps out;
  if (!(params.mu > 0.0) || !(params.k_t > 0.0)) return out;
  struct Change {
    int q, i, j;
    Vec3 du, r, n;
    bool limited;
  };
  std::vector<Change> changes;
  const int n = int(p.size());
  for (int i = 0; i < n; ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const int j = list.partner[q];
      const Vec3 shift = box.shift(list.image[q]);
      PairKinematics k;
      k.r = p.position[i] - (p.position[j] + shift);
      k.a1 = p.radius[i];
      k.a2 = p.radius[j];
      const double dist = norm(k.r);
      const double delta = k.a1 + k.a2 - dist;
      if (!(delta > 0.0) || contact_at_coulomb_limit(history.spring[q], delta, params)) continue;
      k.U1 = p.velocity[i];
      k.U2 = p.velocity[j] + flow.gradient * shift;
      k.W1 = p.angular_velocity[i];
      k.W2 = p.angular_velocity[j];
      const Vec3 nrm = k.r / dist;
      const Vec3 u0 = project_spring(history.spring[q], nrm);
      const GrownSpring g = grown_spring(u0, contact_slip_velocity(k, nrm), nrm, dt, delta, params);
      if (g.limited != (capped[std::size_t(q)] != 0)) ++out.changed;
      if (g.limited || capped[std::size_t(q)]) changes.push_back({q, i, j, g.limited ? g.spring - u0 : Vec3{}, k.r, nrm, g.limited});
    }
  if (out.changed == 0) return out;
  for (const Change& c : changes) {
    const Vec3 ddu = c.du - applied[std::size_t(c.q)];
    const Vec3 df = -params.k_t * ddu;
    const Vec3 nxdu = cross(c.n, ddu);
    p.force[c.i] += df;
    p.force[c.j] -= df;
    p.torque[c.i] += (p.radius[c.i] * params.k_t) * nxdu;
    p.torque[c.j] += (p.radius[c.j] * params.k_t) * nxdu;
    out.stress_change -= outer(df, c.r);
    applied[std::size_t(c.q)] = c.du;
    capped[std::size_t(c.q)] = c.limited ? 1 : 0;
  }
  out.stress_change *= 1.0 / box.volume();
  return out;
}

}  // namespace rheodem
