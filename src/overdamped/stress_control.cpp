#include "overdamped/stress_control.hpp"

#include "overdamped/contact_resistance.hpp"
#include "forces/pair_geometry.hpp"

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
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    const bool lubricated = lubrication && lubrication_acts(g.gap, lub);
    const bool touching = contacts.acts() && g.touching();
    if (!lubricated && !touching) return;
    const PairKinematics k = pair_kinematics(g, flow, p);
    Vec3 f;
    if (lubricated)
      f += pair_resistance_force(k, g.n, lubrication_scalars(g.gap, lubrication_coefficients(g.a1, g.a2), lub),
                                 lub.eta_f)
               .force1;
    if (touching) {
      const Vec3 spring = contacts.history ? contacts.history->spring[g.q] : Vec3{};
      f += pair_resistance_force(k, g.n,
                                 contact_matrix_scalars(g.a1, g.a2, -g.gap, spring, contacts.dt, contacts.params),
                                 1.0)
               .force1;
    }
    s -= outer(f, g.r);
  });
  return (1.0 / box.volume()) * s;
}

}  // namespace rheodem
