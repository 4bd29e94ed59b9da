#include "overdamped/stress_control.hpp"

#include "overdamped/contact_resistance.hpp"

namespace rheodem {

std::optional<FlowControl> flow_control(const std::string& name) {
  if (name == "rate") return FlowControl::rate;
  if (name == "stress") return FlowControl::stress;
  if (name == "pressure") return FlowControl::pressure;
  return std::nullopt;
}

const char* flow_control_name(FlowControl c) {
  switch (c) {
    case FlowControl::rate: return "rate";
    case FlowControl::stress: return "stress";
    case FlowControl::pressure: return "pressure";
  }
  return "?";
}

double controlled_scalar(const StressTarget& t, const Mat3& sigma) {
  const Mat3 s = symmetric_part(sigma);
  if (t.control == FlowControl::pressure) return -trace(s) / 3.0;
  return scalar_component(t.flow, s, t.unit_strain_rate);
}

Mat3 linear_pair_stress(const Box& box, const ImposedFlow& flow, const Particles& p, const PairList& list,
                        bool lubrication, const LubricationParams& lub, const ImplicitContacts& contacts) {
  Mat3 s;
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
      const double gap = dist - (k.a1 + k.a2);
      const bool lubricated = lubrication && lubrication_acts(gap, lub);
      const bool touching = contacts.dt > 0.0 && gap < 0.0;
      if (!lubricated && !touching) continue;
      k.U1 = p.velocity[i];
      k.U2 = p.velocity[j] + flow.gradient * shift;
      k.W1 = p.angular_velocity[i];
      k.W2 = p.angular_velocity[j];
      const Vec3 nrm = k.r / dist;
      Vec3 f;
      if (lubricated)
        f += pair_resistance_force(k, nrm, lubrication_scalars(gap, lubrication_coefficients(k.a1, k.a2), lub),
                                   lub.eta_f)
                 .force1;
      if (touching) {
        const Vec3 spring = contacts.history ? contacts.history->spring[q] : Vec3{};
        f += pair_resistance_force(k, nrm,
                                   implicit_contact_scalars(k.a1, k.a2, -gap, spring, contacts.dt, contacts.params),
                                   1.0)
                 .force1;
      }
      s -= outer(f, k.r);
    }
  return (1.0 / box.volume()) * s;
}

}  // namespace rheodem
