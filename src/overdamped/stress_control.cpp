#include "overdamped/stress_control.hpp"

#include "overdamped/contact_resistance.hpp"
#include "overdamped/listed_pair.hpp"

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
      const PairKinematics k = listed_pair_kinematics(box, flow, p, list, i, q);
      const double dist = norm(k.r);
      const double gap = dist - (k.a1 + k.a2);
      const bool lubricated = lubrication && lubrication_acts(gap, lub);
      const bool touching = contacts.acts() && gap < 0.0;
      if (!lubricated && !touching) continue;
      const Vec3 nrm = k.r / dist;
      Vec3 f;
      if (lubricated)
        f += pair_resistance_force(k, nrm, lubrication_scalars(gap, lubrication_coefficients(k.a1, k.a2), lub),
                                   lub.eta_f)
                 .force1;
      if (touching) {
        const Vec3 spring = contacts.history ? contacts.history->spring[q] : Vec3{};
        f += pair_resistance_force(k, nrm,
                                   contact_matrix_scalars(k.a1, k.a2, -gap, spring, contacts.dt, contacts.params),
                                   1.0)
                 .force1;
      }
      s -= outer(f, k.r);
    }
  return (1.0 / box.volume()) * s;
}

}  // namespace rheodem
