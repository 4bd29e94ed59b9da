#include "overdamped/force_balance.hpp"

#include "overdamped/contact_resistance.hpp"
#include "forces/pair_geometry.hpp"

namespace rheodem {

namespace {
// b += F_c (from p.force, p.torque); x = V - V_inf (the solver's starting guess).
void add_forces_and_guess(const ImposedFlow& flow, const Particles& p, Eigen::VectorXd& b, Eigen::VectorXd& x) {
  const int n = int(p.size());
  x.resize(6 * n);
  for (int i = 0; i < n; ++i) {
    const Vec3 du = p.velocity[i] - flow.velocity(p.position[i]);
    const Vec3 dw = p.angular_velocity[i] - flow.angular_velocity;
    for (int k = 0; k < 3; ++k) {
      b(6 * i + k) += p.force[i][k];
      b(6 * i + 3 + k) += p.torque[i][k];
      x(6 * i + k) = du[k];
      x(6 * i + 3 + k) = dw[k];
    }
  }
}

void set_velocities(const ImposedFlow& flow, const Eigen::VectorXd& x, Particles& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] = flow.velocity(p.position[i]) + Vec3{x(6 * i), x(6 * i + 1), x(6 * i + 2)};
    p.angular_velocity[i] = flow.angular_velocity + Vec3{x(6 * i + 3), x(6 * i + 4), x(6 * i + 5)};
  }
}
}  // namespace

SolveReport solve_force_balance(const Box& box, const ImposedFlow& flow, const PairList& list,
                                bool lubrication, const LubricationParams& lub,
                                const ImplicitContacts& contacts, Particles& p, ResistanceSolver& solver) {
  const ResistanceSystem sys = assemble_resistance(box, flow, p, list, lubrication, lub, contacts);
  Eigen::VectorXd b = sys.rhs_E;
  Eigen::VectorXd x;
  add_forces_and_guess(flow, p, b, x);
  const SolveReport r = solver.solve(sys.R, b, x);
  if (r.ok) set_velocities(flow, x, p);
  return r;
}

SolveReport solve_force_balance_with_rate_response(const Box& box, const ImposedFlow& flow,
                                                   const ImposedFlow& unit_flow, const PairList& list,
                                                   bool lubrication, const LubricationParams& lub,
                                                   const ImplicitContacts& contacts, Particles& p,
                                                   ResistanceSolver& solver, Eigen::VectorXd& unit_response) {
  const ResistanceSystem sys = assemble_resistance(box, unit_flow, p, list, lubrication, lub, contacts);
  Eigen::VectorXd b = flow.rate * sys.rhs_E;
  Eigen::VectorXd x;
  add_forces_and_guess(flow, p, b, x);
  unit_response = Eigen::VectorXd::Zero(sys.rhs_E.size());
  const SolveReport r = solver.solve(sys.R, b, x, sys.rhs_E, unit_response);
  if (r.ok) set_velocities(flow, x, p);
  return r;
}

void subtract_contact_growth(const Box& box, const ImposedFlow& flow, const PairList& list,
                             const ContactHistory& history, double dt, const ContactParams& params,
                             Particles& p) {
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    const double delta = -g.gap;
    if (!(delta > 0.0)) return;
    const PairForce f = pair_resistance_force(
        pair_kinematics(g, flow, p), g.n,
        implicit_contact_and_history_scalars(g.a1, g.a2, delta, history, g.q, dt, params),
        1.0);
    p.force[g.i] -= f.force1;
    p.force[g.j] += f.force1;
    p.torque[g.i] -= f.torque1;
    p.torque[g.j] -= f.torque2;
  });
}

void mark_sliding_contacts(const Box& box, const Particles& p, const PairList& list,
                           const ContactParams& params, ContactHistory& history) {
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    const std::size_t q = std::size_t(g.q);
    if (!history.touching[q]) return;
    history.sliding[q] = g.touching() && contact_at_coulomb_limit(history.spring[q], -g.gap, params) ? 1 : 0;
  });
}

}  // namespace rheodem
