#include "sim/inertialess_step.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "box/matrix_exponential.hpp"
#include "forces/lubrication.hpp"
#include "forces/lubrication_coefficients.hpp"
#include "forces/pair_geometry.hpp"
#include "integrate/velocity_verlet.hpp"
#include "observables/stress.hpp"
#include "overdamped/contact_jacobian.hpp"
#include "overdamped/contact_resistance.hpp"
#include "overdamped/force_balance.hpp"
#include "overdamped/spring_growth.hpp"
#include "overdamped/stress_control.hpp"
#include "sim/simulation.hpp"

namespace rheodem {

InertialessStep::InertialessStep(const SimulationSettings& s)
    : solver_(std::make_unique<ResistanceSolver>(s.overdamped.solver, s.overdamped.tolerance)) {}

void InertialessStep::initial_forces(Simulation& sim) {
  sim_ = &sim;
  // With exact springs the state's velocities balance its own contact forces (as after
  // every step), and a stress-controlled run's rate gives the target exactly.
  settle(sim_->s_.overdamped.exact_springs ? 0.0 : implicit_dt(sim_->s_.dt));
}

void InertialessStep::step(Simulation& sim, bool) {
  sim_ = &sim;
  step_overdamped();
}

double InertialessStep::implicit_dt(double h) const {
  return sim_->s_.overdamped.scheme == OverdampedScheme::midpoint ? 0.5 * h : h;
}

void InertialessStep::solve_velocities(const Box& box, const ImposedFlow& flow, Particles& p, const ContactHistory& h,
                                  double implicit_dt) {
  last_solve_ = solve_force_balance(box, flow, sim_->nl_.pairs(), sim_->s_.interactions.lubrication, sim_->s_.interactions.lub,
                                    implicit_contacts(implicit_dt, &h), p, *solver_);
  check_solve();
}

ImplicitContacts InertialessStep::implicit_contacts(double dt, const ContactHistory* h) const {
  ImplicitContacts ic;
  if (!sim_->s_.interactions.contacts) return ic;
  ic.params = sim_->s_.interactions.contact;
  ic.history = h;
  if (sim_->s_.overdamped.implicit_springs && dt > 0.0) ic.dt = dt;
  return ic;
}

void InertialessStep::check_solve() const {
  if (last_solve_.ok) return;
  std::ostringstream msg;
  msg << "the force balance could not be solved at step " << sim_->step_ << " (strain " << sim_->strain() << "): "
      << (sim_->s_.overdamped.solver == SolverKind::cholmod && last_solve_.iterations == 0
              ? "the Cholesky factorisation failed (the resistance matrix is not positive definite)"
          : last_solve_.iterations == 0
              ? "no preconditioner could be made (the network preconditioner's diagonal remainder is not positive "
                "definite, and the incomplete Cholesky factor fails even with its diagonal doubled)"
          : last_solve_.gmres
              ? "GMRES (the Newton iterations' nonsymmetric solve, with sliding contacts) did not reach "
                "overdamped.tolerance"
              : "the conjugate gradient did not reach overdamped.tolerance")
      << "; residual " << last_solve_.residual;
  throw SimulationError(msg.str(), sim_->step_);
}

void InertialessStep::solve_controlled(const Box& box, ImposedFlow& flow, Particles& p, const ContactHistory& h,
                                  double implicit_dt, const Mat3& contact_stress) {
  const ImplicitContacts ic = implicit_contacts(implicit_dt, &h);
  // The balance at the current rate g0 and the response per unit rate: V(g) = V(g0) + (g - g0) u_1.
  const double g0 = sim_->rate_;
  const ImposedFlow unit = sim_->controlled_flow(1.0);
  Eigen::VectorXd u1;
  flow = sim_->controlled_flow(g0);
  last_solve_ = solve_force_balance_with_rate_response(box, flow, unit, sim_->nl_.pairs(), sim_->s_.interactions.lubrication,
                                                       sim_->s_.interactions.lub, ic, p, *solver_, u1);
  check_solve();
  // The stress at g0 and per unit rate (stress_control.hpp).
  const double eta_f = sim_->s_.interactions.eta_f;
  const bool lub = sim_->s_.interactions.lubrication;
  const Mat3 at_g0 = fluid_stress(flow, eta_f) + einstein_stress(box, flow, p, eta_f) + contact_stress +
                     linear_pair_stress(box, flow, p, sim_->nl_.pairs(), lub, sim_->s_.interactions.lub, ic);
  response_ = p;
  for (std::size_t i = 0; i < p.size(); ++i) {
    response_.velocity[i] = unit.velocity(p.position[i]) + Vec3{u1(6 * i), u1(6 * i + 1), u1(6 * i + 2)};
    response_.angular_velocity[i] = unit.angular_velocity + Vec3{u1(6 * i + 3), u1(6 * i + 4), u1(6 * i + 5)};
  }
  const Mat3 per_rate = fluid_stress(unit, eta_f) + einstein_stress(box, unit, p, eta_f) +
                        linear_pair_stress(box, unit, response_, sim_->nl_.pairs(), lub, sim_->s_.interactions.lub, ic);
  const double s0 = controlled_scalar(sim_->s_.control, at_g0), s1 = controlled_scalar(sim_->s_.control, per_rate);
  const double g = g0 + (sim_->s_.control.value - s0) / s1;
  if (!std::isfinite(g)) {
    std::ostringstream msg;
    msg << "no rate holds flow." << flow_control_name(sim_->s_.control.control) << " = " << sim_->s_.control.value
        << " at step " << sim_->step_ << " (strain " << sim_->strain() << "): the stress does not respond to the rate ("
        << s1 << " per unit rate)";
    throw SimulationError(msg.str(), sim_->step_);
  }
  const double dg = g - g0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] += dg * response_.velocity[i];
    p.angular_velocity[i] += dg * response_.angular_velocity[i];
  }
  sim_->rate_ = g;
  flow = sim_->controlled_flow(g);
  controlled_value_ = s0 + dg * s1;
}

void InertialessStep::settle(double implicit_dt) {
  const InteractionSettings contact = non_hydrodynamic(sim_->s_.interactions);
  sim_->check_force_report(compute_forces(sim_->box_, sim_->flow_, sim_->nl_.pairs(), contact, 0.0, sim_->p_, sim_->history_, scratch_));
  if (sim_->controlled())
    solve_controlled(sim_->box_, sim_->flow_, sim_->p_, sim_->history_, implicit_dt,
                     measure_stress(sim_->box_, sim_->flow_, sim_->p_, sim_->nl_.pairs(), scratch_, sim_->history_, contact).non_hydrodynamic());
  else
    solve_velocities(sim_->box_, sim_->flow_, sim_->p_, sim_->history_, implicit_dt);
  sim_->evaluate_forces(0.0);
  mark_sliding_contacts(sim_->box_, sim_->p_, sim_->nl_.pairs(), sim_->s_.interactions.contact, sim_->history_);
}

namespace {
// Per listed pair: whether it touches in `p` (1) or not (0).
std::vector<char> touching_pairs(const Box& box, const Particles& p, const PairList& list) {
  std::vector<char> out(std::size_t(list.size()), 0);
  for_each_listed_pair(box, p, list, [&](const PairGeometry& pair) { out[std::size_t(pair.q)] = pair.touching(); });
  return out;
}
}  // namespace

bool InertialessStep::midpoint_velocities(double h, const Mat3& half_affine, ImposedFlow& half_flow,
                                     Particles& half, ContactHistory& springs) {
  const double half_h = 0.5 * h;
  const InteractionSettings contact = non_hydrodynamic(sim_->s_.interactions);
  half = sim_->p_;
  springs = sim_->history_;
  // Predictor: springs and positions over half the step with the velocities of its start.
  compute_forces(sim_->box_, sim_->flow_, sim_->nl_.pairs(), contact, half_h, half, springs, scratch_);
  drift(half, half_h, sim_->flow_.gradient, half_flow.gradient, half_affine, sim_->flow_.stagnation_point);
  // The cell deformed affinely over the half step, in the list's basis (no remap).
  const Box half_box(half_affine * sim_->box_.lattice());
  if (sim_->nl_.needs_rebuild(half_box, half.position)) return false;
  sim_->check_force_report(compute_forces(half_box, half_flow, sim_->nl_.pairs(), contact, 0.0, half, springs, scratch_));
  // Corrector: hydrodynamics at the midpoint; contact springs taken implicitly over the
  // whole step from its start (backward Euler, scheme.hpp), so their forces at the
  // midpoint lose the growth the predictor gave them.
  const bool implicit = sim_->s_.overdamped.implicit_springs && sim_->s_.interactions.contacts;
  // Stress control holds the stress of the same contact forces: the midpoint's, less the
  // predictor's growth when springs are implicit.
  Mat3 contact_stress;
  if (sim_->controlled()) {
    contact_stress =
        measure_stress(half_box, half_flow, half, sim_->nl_.pairs(), scratch_, springs, contact).non_hydrodynamic();
    if (implicit)
      contact_stress -= linear_pair_stress(half_box, half_flow, half, sim_->nl_.pairs(), false, sim_->s_.interactions.lub,
                                           implicit_contacts(half_h, &springs).springs_only());
  }
  if (implicit) subtract_contact_growth(half_box, half_flow, sim_->nl_.pairs(), springs, half_h, sim_->s_.interactions.contact, half);
  const double corrector_dt = implicit ? h : 0.0;
  if (sim_->controlled()) solve_controlled(half_box, half_flow, half, springs, corrector_dt, contact_stress);
  else solve_velocities(half_box, half_flow, half, springs, corrector_dt);
  // The springs over the whole step with the midpoint velocities, at the midpoint geometry;
  // the contacts of the step's start that it shows open keep theirs
  // (overdamped/spring_growth.hpp).
  springs = sim_->history_;
  compute_forces(half_box, half_flow, sim_->nl_.pairs(), contact, h, half, springs, scratch_);
  if (keeps_springs(contact))
    grow_springs_of_pairs_open_at(half_box, half_flow, half, sim_->nl_.pairs(),
                                  touching_pairs(sim_->box_, sim_->p_, sim_->nl_.pairs()), sim_->history_, h, contact,
                                  springs);
  return true;
}

int InertialessStep::substeps(double span) const {
  const OverdampedSettings& o = sim_->s_.overdamped;
  double n = 1.0;
  if (o.max_displacement > 0.0) {
    double fastest = 0.0;  // largest velocity relative to the flow
    for (std::size_t i = 0; i < sim_->p_.size(); ++i)
      fastest = std::max(fastest, norm(sim_->p_.velocity[i] - sim_->flow_.velocity(sim_->p_.position[i])));
    n = std::ceil(fastest * span / o.max_displacement - 1e-12);
  }
  if (o.friction_strain_step > 0.0) {
    // The strain of the span at the rate now (a stress-controlled run's solved rate; an
    // oscillation's peak rate).
    const double rate = sim_->controlled() ? sim_->rate_ : std::abs(sim_->protocol_[sim_->seg_].rate);
    n = std::max(n, friction_substeps(rate * span, o.friction_strain_step));
  }
  return !(n <= double(kMaxSubsteps)) ? kMaxSubsteps + 1 : std::max(1, int(n));  // NaN: too many
}

void InertialessStep::step_overdamped() {
  // Sub-steps are chosen afresh before each one from the velocities then (a contact that
  // forms within a step speeds particles up) and the frictional strain bound, and each
  // failure (Newton or GMRES not converging, a midpoint's half step leaving the neighbour
  // list) halves the sub-step those bounds set: `halvings` divides it, not the step.
  double start = sim_->segment_time(sim_->step_), end = sim_->segment_time(sim_->step_ + 1);
  if (sim_->controlled()) {
    // The step follows the rate solved at this state (stress_control.hpp).
    if (!(sim_->rate_ > 0.0)) {
      std::ostringstream msg;
      msg << "the flow arrested at step " << sim_->step_ << " (strain " << sim_->strain() << "): the rate that holds flow."
          << flow_control_name(sim_->s_.control.control) << " = " << sim_->s_.control.value << " is " << sim_->rate_
          << " (the contacts alone carry that stress: the suspension is jammed at it)";
      throw SimulationError(msg.str(), sim_->step_);
    }
    start = 0.0;
    end = std::min({sim_->s_.strain_step / sim_->rate_, kMaxStepGrowth * sim_->last_dt_, sim_->s_.max_dt});
  }
  double t = start;
  int taken = 0, halvings = 0, streak = 0;  // streak: sub-steps in a row since the last halving or growth
  newton_solves_ = 0;
  while (t < end) {
    const int n = substeps_after_failures(substeps(end - t), halvings);
    const double t1 = n == 1 ? end : t + (end - t) / n;
    if (taken + n > kMaxSubsteps) {
      std::ostringstream msg;
      msg << "step " << sim_->step_ << " (strain " << sim_->strain() << ") needs more than " << kMaxSubsteps << " sub-steps";
      if (!newton_failed_)
        msg << " of overdamped.max_displacement: particles move too fast relative to the flow (an unstable state?)";
      else {
        msg << ": the implicit springs' Newton iterations did not reach overdamped.tolerance (in "
            << kMaxNewtonIterations << " iterations, or their residual stopped falling) even in sub-steps of 1/" << n
            << " of the remaining step";
        if (gmres_failed_)
          msg << " (a GMRES solve of a Newton correction, with sliding contacts, did not reach "
                 "overdamped.tolerance either; residual "
              << last_solve_.residual << ")";
      }
      throw SimulationError(msg.str(), sim_->step_);
    }
    if (!advance_overdamped(t, t1)) {
      ++halvings;
      streak = 0;
      continue;
    }
    // The next sub-step at most twice this one (the state that needed it is still near),
    // and only after kGrowthStreak sub-steps in a row succeeded at this division: a sub-step
    // that had to be halved is most often followed by another that has to be.
    if (++streak >= kGrowthStreak) {
      halvings = std::max(halvings - 1, 0);
      streak = 0;
    }
    t = t1;
    ++taken;
  }
  last_substeps_ = taken;
  if (sim_->controlled()) sim_->last_dt_ = end - start;
  ++sim_->step_;
}

bool InertialessStep::advance_overdamped(double t0, double t1) {
  if (sim_->s_.overdamped.exact_springs && sim_->s_.overdamped.implicit_springs &&
      (sim_->s_.interactions.contacts || !central_laws_in_use(sim_->s_.interactions).empty()))
    return advance_implicit(t0, t1);
  const Segment& seg = sim_->protocol_[sim_->seg_];
  const Vec3& x0 = sim_->flow_.stagnation_point;
  const double h = t1 - t0;
  const bool ctl = sim_->controlled();
  // The cell strain over a time s from the step's start at the rate of the flow now (stress
  // control: the rate solved there; the midpoint's replaces it below).
  auto strain_over = [&](double s0, double s1) {
    return ctl ? sim_->rate_ * (s1 - s0) : seg.cell_strain(s1) - seg.cell_strain(s0);
  };
  ImposedFlow next = seg.oscillatory ? sim_->flow_at(t1) : sim_->flow_;
  Mat3 affine = h == sim_->s_.dt && !seg.oscillatory && !ctl ? sim_->affine_step_
                                                        : matrix_exponential(strain_over(t0, t1) * seg.gradient);
  double step_strain = strain_over(t0, t1);
  const bool midpoint = sim_->s_.overdamped.scheme == OverdampedScheme::midpoint;
  if (!midpoint) {
    // The springs over the step with the velocities that balance the forces at its start.
    compute_forces(sim_->box_, sim_->flow_, sim_->nl_.pairs(), non_hydrodynamic(sim_->s_.interactions), h, sim_->p_, sim_->history_, scratch_);
  } else {
    const double th = t0 + 0.5 * h;
    ImposedFlow half_flow = seg.oscillatory ? sim_->flow_at(th) : sim_->flow_;
    Mat3 half_affine = matrix_exponential(strain_over(t0, th) * seg.gradient);
    Particles& half = half_;
    if (!midpoint_velocities(h, half_affine, half_flow, half, half_springs_)) {
      sim_->rebuild();  // a list for the current positions, then the predictor again
      if (!midpoint_velocities(h, half_affine, half_flow, half, half_springs_)) return false;  // a shorter step
    }
    if (ctl) {
      // The step runs at the midpoint's rate (the exponential midpoint rule with its gradient).
      step_strain = sim_->rate_ * h;
      affine = matrix_exponential(step_strain * seg.gradient);
      half_affine = matrix_exponential((0.5 * step_strain) * seg.gradient);
      next = half_flow;
    }
    std::swap(sim_->history_, half_springs_);
    // The drift below moves y -> exp(Gamma h) y + h u with u = U - Gamma y: give it the
    // midpoint's velocity relative to the flow, carried to the step's end by the affine
    // half step (the exponential midpoint rule, y' = Gamma y + u; without that factor
    // the scheme is only first order).
    for (std::size_t i = 0; i < sim_->p_.size(); ++i) {
      sim_->p_.velocity[i] = half_affine * (half.velocity[i] - half_flow.gradient * (half.position[i] - x0)) +
                       sim_->flow_.gradient * (sim_->p_.position[i] - x0);
      sim_->p_.angular_velocity[i] = half.angular_velocity[i];
    }
  }
  drift(sim_->p_, h, sim_->flow_.gradient, next.gradient, affine, x0);
  sim_->flow_ = next;
  if (ctl) {
    sim_->clock_time_ += h;
    sim_->clock_strain_ += step_strain;
  }
  sim_->enter_cell(ctl ? sim_->clock_strain_ : seg.cell_strain(t1));
  settle(implicit_dt(h));
  return true;
}


namespace {
// Forces and torques of every particle as one vector (6 per particle).
Eigen::VectorXd gather_forces(const Particles& p) {
  Eigen::VectorXd f(6 * p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      f(Eigen::Index(6 * i) + k) = p.force[i][k];
      f(Eigen::Index(6 * i) + 3 + k) = p.torque[i][k];
    }
  return f;
}

// Velocities and angular velocities relative to the flow, as one vector.
Eigen::VectorXd relative_velocities(const ImposedFlow& flow, const Particles& p) {
  Eigen::VectorXd u(6 * p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 du = p.velocity[i] - flow.velocity(p.position[i]);
    const Vec3 dw = p.angular_velocity[i] - flow.angular_velocity;
    for (int k = 0; k < 3; ++k) {
      u(Eigen::Index(6 * i) + k) = du[k];
      u(Eigen::Index(6 * i) + 3 + k) = dw[k];
    }
  }
  return u;
}

Vec3 translation(const Eigen::VectorXd& u, std::size_t i) { return {u(6 * i), u(6 * i + 1), u(6 * i + 2)}; }
Vec3 rotation(const Eigen::VectorXd& u, std::size_t i) { return {u(6 * i + 3), u(6 * i + 4), u(6 * i + 5)}; }

// p's velocities set to flow's plus u.
void set_velocities(const ImposedFlow& flow, const Eigen::VectorXd& u, Particles& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] = flow.velocity(p.position[i]) + translation(u, i);
    p.angular_velocity[i] = flow.angular_velocity + rotation(u, i);
  }
}

// A lubricated pair of the Euler scheme's geometry g: its normal resistance XA (eta_f
// included) and normal there.
struct NormalLubrication {
  int i = 0, j = 0, q = 0;
  double xa = 0.0, dist = 0.0;
  Vec3 n, shift;
};

std::vector<NormalLubrication> normal_lubrication(const Box& box, const Particles& p, const PairList& list,
                                                  const LubricationParams& lub) {
  std::vector<NormalLubrication> out;
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    if (!lubrication_acts(g.gap, lub)) return;
    NormalLubrication l;
    l.i = g.i;
    l.j = g.j;
    l.q = g.q;
    l.dist = g.dist;
    l.xa = lub.eta_f * lubrication_scalars(g.gap, lubrication_coefficients(g.a1, g.a2), lub).xa;
    l.n = g.n;
    l.shift = g.shift;
    out.push_back(l);
  });
  return out;
}

}  // namespace

bool InertialessStep::trial_step(const Box& gbox, const ImposedFlow& gflow, const Particles& g, const Eigen::VectorXd& u,
                            const Mat3& M, double h, const Mat3& affine, const ImposedFlow& next) {
  const InteractionSettings contact = non_hydrodynamic(sim_->s_.interactions);
  const Vec3& x0 = sim_->flow_.stagnation_point;
  // The springs grow over the step with the slip of the velocities at g's geometry,
  // uncapped: the Coulomb limit is that of the overlap at the step's end (backward Euler).
  InteractionSettings growth = contact;
  if (growth.contact.mu > 0.0) growth.contact.mu = std::numeric_limits<double>::infinity();
  if (growth.contact.mu_r > 0.0) growth.contact.mu_r = std::numeric_limits<double>::infinity();
  trial_start_ = g;
  set_velocities(gflow, u, trial_start_);
  trial_grown_ = sim_->history_;
  compute_forces(gbox, gflow, sim_->nl_.pairs(), growth, h, trial_start_, trial_grown_, scratch_);
  // The contacts of the step's start that g shows open keep their springs
  // (overdamped/spring_growth.hpp; none in the Euler scheme, where g is the start).
  grow_springs_of_pairs_open_at(gbox, gflow, trial_start_, sim_->nl_.pairs(), touching_, sim_->history_, h, growth,
                                trial_grown_);
  trial_springs_ = trial_grown_;
  // The positions: y -> exp(Gamma h) y + h M u (drift, with U = Gamma y + M u at the start).
  trial_ = sim_->p_;
  for (std::size_t i = 0; i < sim_->p_.size(); ++i) {
    trial_.velocity[i] = M * translation(u, i) + gflow.gradient * (sim_->p_.position[i] - x0);
    trial_.angular_velocity[i] = trial_start_.angular_velocity[i];
  }
  drift(trial_, h, gflow.gradient, next.gradient, affine, x0);
  trial_box_ = Box(affine * sim_->box_.lattice());
  trial_flow_ = next;
  if (sim_->nl_.needs_rebuild(trial_box_, trial_.position)) return false;
  const ForceReport r = compute_forces(trial_box_, next, sim_->nl_.pairs(), contact, 0.0, trial_, trial_springs_, scratch_);
  return r.finite;
}

InertialessStep::NewtonOutcome InertialessStep::solve_implicit_step(const Box& gbox, const ImposedFlow& gflow,
                                                           const Particles& g, double h, const ImposedFlow& next,
                                                           const Mat3& affine, const Mat3& M) {
  const bool midpoint = sim_->s_.overdamped.scheme == OverdampedScheme::midpoint;
  // The imposed flow the hydrodynamics see: the midpoint's; in the Euler scheme the step's
  // mean, (exp(Gamma h) - I) / h, so that the velocities they resist are the displacements
  // of the step over h (with Gamma itself a pair held at rest by a contact would seem to
  // approach at Gamma^2 h r / 2, and lubrication would carry a share of its load).
  ImposedFlow hflow = gflow;
  if (!midpoint) {
    hflow = ImposedFlow::from_gradient((1.0 / h) * (affine - Mat3::identity()), gflow.rate);
    hflow.stagnation_point = gflow.stagnation_point;
  }
  // The hydrodynamics (drag, lubrication, contact dashpots) at g: R and F_E.
  const ResistanceSystem sys = assemble_resistance(gbox, hflow, g, sim_->nl_.pairs(), sim_->s_.interactions.lubrication,
                                                   sim_->s_.interactions.lub, implicit_contacts(0.0, &sim_->history_));
  // The guess: the state's velocities relative to its flow (the last step's solution; the
  // midpoint's predictor keeps them, and a stress-controlled trial rate changes only the
  // affine part).
  Eigen::VectorXd u = relative_velocities(sim_->flow_, sim_->p_);
  const double tol = sim_->s_.overdamped.tolerance;
  // The residual rounding leaves: positions are known to a few units in the last place of
  // their coordinates, so each contact's force to about k_n times that.
  double extent = 0.0;
  for (const Vec3& x : sim_->p_.position) extent = std::max({extent, std::abs(x.x), std::abs(x.y), std::abs(x.z)});
  const double rounding = 16.0 * std::numeric_limits<double>::epsilon() * sim_->s_.interactions.contact.k_n *
                          std::max(extent, 1.0) * std::sqrt(double(sim_->nl_.pairs().size()) + 1.0);
  SolveReport report;
  report.ok = true;
  newton_residuals_.clear();
  Eigen::VectorXd Ru, balance;
  double scale = 0.0;
  // The Euler scheme's lubrication resists the pair's normal motion over the step, the
  // change of its separation over h (a secant), not the normal part of its velocities at g:
  // those see a pair turning at constant separation approach at h |U_t|^2 / 2r, a load
  // that lubrication's resistance (hundreds of times the drag) turns into a large force.
  // The correction XA n (n . dU - (|r_end| - |r|) / h) leaves the Jacobian unchanged to
  // first order in h.
  std::vector<NormalLubrication> secant;
  if (!midpoint && sim_->s_.interactions.lubrication)
    secant = normal_lubrication(gbox, g, sim_->nl_.pairs(), sim_->s_.interactions.lub);
  // The step's end at velocities v, and the residual of its force balance (false: the end
  // left the list's reach or a force is not finite).
  auto evaluate = [&](const Eigen::VectorXd& v, double& residual) {
    if (!trial_step(gbox, hflow, g, v, M, h, affine, next)) return false;
    Eigen::VectorXd Fc = gather_forces(trial_);
    for (const NormalLubrication& l : secant) {
      const Vec3 dU = hflow.velocity(g.position[l.i]) + translation(v, std::size_t(l.i)) -
                      (hflow.velocity(g.position[l.j] + l.shift) + translation(v, std::size_t(l.j)));
      const double dist_end = listed_pair_geometry(trial_box_, trial_, sim_->nl_.pairs(), l.i, l.q).dist;
      const Vec3 f = (l.xa * (dot(l.n, dU) - (dist_end - l.dist) / h)) * l.n;
      for (int x = 0; x < 3; ++x) {
        Fc(6 * l.i + x) += f[x];
        Fc(6 * l.j + x) -= f[x];
      }
    }
    balance = sys.rhs_E + Fc;
    sys.R.multiply(v, Ru);
    scale = sys.rhs_E.norm() + Fc.norm();
    residual = (balance - Ru).norm();
    return true;
  };
  touching_ = touching_pairs(sim_->box_, sim_->p_, sim_->nl_.pairs());
  // Each listed pair's block of the matrix (for the active-set step, friction only).
  BlockMatrix block_pattern;
  const std::vector<int> pblock = sim_->s_.interactions.contacts && sim_->s_.interactions.contact.mu > 0.0
                                      ? pair_blocks(sim_->nl_.pairs(), int(g.size()), block_pattern)
                                      : std::vector<int>{};
  double residual = 0.0;
  if (!evaluate(u, residual)) return NewtonOutcome::left_list;
  // The pairs the last full Newton step closed but its line search left apart: the next
  // iterate enters them as springs (as the first does the state's contacts), so that its
  // correction sees the contacts it is about to make; without them it presses the pairs
  // into overlap again and the line search cuts once more.
  std::vector<char> closing(std::size_t(sim_->nl_.pairs().size()), 0);
  bool closing_any = false;
  for (int k = 0;; ++k) {
    newton_residuals_.push_back(scale > 0.0 ? residual / scale : 0.0);
    if (residual <= std::max(tol * scale, rounding)) {
      report.residual = newton_residuals_.back();
      report.newton = k;
      last_solve_ = report;
      return NewtonOutcome::converged;
    }
    if (k == kMaxNewtonIterations) return NewtonOutcome::not_converged;
    // A stalled Newton solve gives up early: the shorter step it then takes is cheaper than
    // the iterations left (Newton that converges halves its residual at least every few).
    if (k >= 2 * kStallWindow &&
        newton_residuals_.back() > 0.5 * newton_residuals_[std::size_t(k - kStallWindow)])
      return NewtonOutcome::not_converged;
    // Nothing acts at this trial (no pair touches or is lubricated): R u = 0 has the solution
    // u = 0 exactly, the affine motion.
    if (balance.isZero(0.0) && k == 0) {
      u.setZero();
      if (!evaluate(u, residual)) return NewtonOutcome::not_converged;
      continue;
    }
    // Linearised about this trial: F_c(u') = F_c(u) - h K (u' - u), K at the trial's end;
    // J = R + h K.
    BlockMatrix J = sys.R;
    // The first iterate keeps every contact of the state: one the guess has opened is
    // most likely a contact barely loaded, which without its spring the correction would
    // press far into overlap.
    Eigen::VectorXd virtual_force = Eigen::VectorXd::Zero(u.size());
    if (sim_->s_.interactions.contacts)
      add_contact_stiffness(J, nullptr, nullptr, trial_box_, trial_, sim_->nl_.pairs(), trial_springs_, h,
                            sim_->s_.interactions.contact, &trial_grown_,
                            k == 0 ? &touching_ : (closing_any ? &closing : nullptr), &virtual_force);
    add_central_stiffness(J, trial_box_, trial_, sim_->nl_.pairs(), h, sim_->s_.interactions);
    // With friction, the rest of the contacts' exact derivative
    // (overdamped/contact_jacobian.hpp): what the symmetric blocks above leave out (the
    // Coulomb limit's growth with the overlap, the drift factor M, the turn of the normal
    // and of the spring over the step), applied in the products only (GMRES), so that the
    // preconditioner stays that of a positive-definite matrix. Without friction the rest is
    // of relative size g h alone; the pcg on the symmetric blocks then takes a few more
    // Newton solves but less time than GMRES on the exact matrix.
    PairBlocks rest;
    std::vector<SlidingPair> sliding;
    const ContactParams& cp = sim_->s_.interactions.contact;
    if (sim_->s_.interactions.contacts && cp.mu > 0.0)
      for_each_listed_pair(trial_box_, trial_, sim_->nl_.pairs(), [&](const PairGeometry& e) {
        if (!e.touching()) return;
        const std::size_t q = std::size_t(e.q);
        const bool grew = trial_grown_.touching[q];
        const Vec3 n_g = listed_pair_geometry(gbox, g, sim_->nl_.pairs(), e.i, e.q).n;
        const Matrix12 exact = contact_newton_block(e.r, e.a1, e.a2, trial_grown_.spring[q], grew, n_g, M, h, cp);
        if (grew && contact_at_coulomb_limit(trial_springs_.spring[q], -e.gap, cp) && norm2(trial_grown_.spring[q]) > 0.0)
          sliding.push_back({e, n_g, rest.block.size()});
        rest.add(e.i, e.j, exact - contact_stiffness_block(e, trial_springs_.spring[q], &trial_grown_.spring[q], grew, h, cp));
      });
    const NonsymmetricPart coupling = [&rest](const Eigen::VectorXd& x, Eigen::VectorXd& y) { rest.multiply_add(x, y); };
    // The Newton correction J du = g, to half the tolerance. (Solved only to a share of |g|
    // that shrinks with it, the iterates took more solves and as many Krylov iterations.)
    const Eigen::VectorXd misfit = balance - Ru + virtual_force;
    const double target = 0.5 * tol * scale;
    Eigen::VectorXd du = Eigen::VectorXd::Zero(misfit.size());
    const SolveReport r = rest.empty()
                              ? solver_->solve_to(J, misfit, du, target, /*reuse_preconditioner=*/k > 0)
                              : solver_->solve_to(J, coupling, misfit, du, target, k > 0);
    report.iterations += r.iterations;
    report.shift = std::max(report.shift, r.shift);
    ++newton_solves_;
    if (r.ok && !sliding.empty() &&
        !stick_reversing_contacts(sliding, pblock, J, rest, misfit, target, h, M, du, report))
      return NewtonOutcome::not_converged;
    if (!r.ok) {
      last_solve_ = r;
      // GMRES on the nonsymmetric matrix of sliding contacts can stall where the step is
      // long for the contact network (its matrix far from the symmetric part that
      // preconditions it): a shorter step, as when Newton does not converge.
      if (r.gmres) {
        gmres_failed_ = true;
        return NewtonOutcome::not_converged;
      }
      check_solve();
    }
    // The Newton step. A contact that opens or closes along it makes the balance only
    // piecewise linear, so the full step may raise the residual. The balance is (nearly)
    // the gradient of a convex function of u, Phi (drag and lubrication dissipation plus the
    // springs' energy at the step's end over h), whose slope along the step is -r . du: a
    // full step that raises |r| is kept while Phi still falls at its end (r . du >= 0),
    // else cut to where Phi's slope along it vanishes (regula falsi, Illinois).
    // A step whose end leaves the neighbour list's reach (particles carried far by sliding
    // contacts' slip) is shortened until it stays inside.
    const Eigen::VectorXd from = u;
    Eigen::VectorXd step = du;
    const Eigen::VectorXd r0 = balance - Ru;
    double tried = 0.0;
    u = from + step;
    bool inside = evaluate(u, tried);
    for (int cut = 0; !inside; ++cut) {
      if (cut == kMaxLineSearchCuts) return NewtonOutcome::not_converged;
      step *= 0.25;
      u = from + step;
      inside = evaluate(u, tried);
    }
    // `closing` holds, until the line search below is done, which pairs touch at this end.
    for_each_listed_pair(trial_box_, trial_, sim_->nl_.pairs(),
                         [&](const PairGeometry& e) { closing[std::size_t(e.q)] = e.touching(); });
    const double slope0 = r0.dot(step);  // -dPhi/dalpha at alpha = 0
    if (!(tried < (1.0 - 1e-4) * residual) && slope0 > 0.0) {
      double lo = 0.0, s_lo = slope0, hi = 1.0, s_hi = (balance - Ru).dot(step);
      int replaced = 0;  // the end the last point replaced (-1 lo, 1 hi; for Illinois' halving)
      for (int cut = 0; s_hi < 0.0 && cut < kMaxLineSearchCuts; ++cut) {
        const double alpha = lo + (hi - lo) * s_lo / (s_lo - s_hi);
        u = from + alpha * step;
        if (!evaluate(u, tried)) return NewtonOutcome::not_converged;
        const double s = (balance - Ru).dot(step);
        if (s >= 0.0) {
          lo = alpha;
          s_lo = s;
          if (replaced == -1) s_hi *= 0.5;
          replaced = -1;
        } else {
          hi = alpha;
          s_hi = s;
          if (replaced == 1) s_lo *= 0.5;
          replaced = 1;
        }
        if (std::abs(s) <= 1e-3 * slope0) break;
      }
    } else if (!(tried < (1.0 - 1e-4) * residual)) {
      // Not a descent direction of Phi (the first iterate's kept springs): halve on |r|.
      double fraction = 1.0;
      for (int halving = 0; halving < kMaxLineSearchCuts && !(tried < (1.0 - 1e-4 * fraction) * residual); ++halving) {
        fraction *= 0.5;
        u = from + fraction * step;
        if (!evaluate(u, tried)) return NewtonOutcome::not_converged;
      }
    }
    residual = tried;
    // (trial_ is the accepted iterate's end: the line search's last evaluation)
    closing_any = false;
    for_each_listed_pair(trial_box_, trial_, sim_->nl_.pairs(), [&](const PairGeometry& e) {
      char& c = closing[std::size_t(e.q)];
      c = c && !e.touching() ? 1 : 0;
      closing_any = closing_any || c;
    });
  }
}

bool InertialessStep::stick_reversing_contacts(const std::vector<SlidingPair>& sliding, const std::vector<int>& pblock,
                                               const BlockMatrix& J, const PairBlocks& rest,
                                               const Eigen::VectorXd& misfit, double target, double h, const Mat3& M,
                                               Eigen::VectorXd& du, SolveReport& report) {
  const ContactParams& cp = sim_->s_.interactions.contact;
  ContactParams stick = cp;
  stick.mu = std::numeric_limits<double>::infinity();
  BlockMatrix J2;
  PairBlocks rest2;
  Eigen::VectorXd misfit2;
  std::vector<char> on_stick(sliding.size(), 0);
  bool copied = false;  // J2, rest2 and misfit2 made (at the first contact moved)
  for (int pass = 0; pass < kMaxActiveSetPasses; ++pass) {
    int added = 0;
    for (std::size_t s = 0; s < sliding.size(); ++s) {
      if (on_stick[s]) continue;
      const SlidingPair& sp = sliding[s];
      const PairGeometry& e = sp.e;
      const std::size_t q = std::size_t(e.q), i = std::size_t(e.i), j = std::size_t(e.j);
      const Vec3& grown = trial_grown_.spring[q];
      const Vec3 slip = translation(du, i) - translation(du, j) -
                        cross(e.a1 * rotation(du, i) + e.a2 * rotation(du, j), sp.n_g);
      const Vec3 pred = grown + h * (slip - dot(slip, sp.n_g) * sp.n_g);
      const double limit = cp.mu * cp.k_n * (-e.gap);
      if (dot(pred, grown) > 0.0 && cp.k_t * norm(pred) > limit) continue;
      if (!copied) {
        J2 = J;
        rest2 = rest;
        misfit2 = misfit;
        copied = true;
      }
      ++added;
      on_stick[s] = 1;
      const Vec3 p_end = project_spring(grown, e.n);
      const Matrix12 sym_slide = contact_stiffness_block(e, trial_springs_.spring[q], &grown, true, h, cp);
      const Matrix12 sym_stick = contact_stiffness_block(e, p_end, &p_end, true, h, stick);
      add_pair_block(J2, pblock[q], e.i, e.j, sym_stick - sym_slide);
      rest2.block[sp.slot] = contact_newton_block(e.r, e.a1, e.a2, grown, true, sp.n_g, M, h, stick) - sym_stick;
      const Vec3 d = cp.k_t * (p_end - trial_springs_.spring[q]);  // the sticking branch's extra force
      const Vec3 t1 = e.a1 * cross(e.n, d), t2 = e.a2 * cross(e.n, d);
      for (int x = 0; x < 3; ++x) {
        misfit2(6 * e.i + x) -= d[x];
        misfit2(6 * e.i + 3 + x) += t1[x];
        misfit2(6 * e.j + x) += d[x];
        misfit2(6 * e.j + 3 + x) += t2[x];
      }
    }
    if (added == 0) break;
    const NonsymmetricPart coupling2 = [&rest2](const Eigen::VectorXd& x, Eigen::VectorXd& y) { rest2.multiply_add(x, y); };
    du.setZero();
    const SolveReport r2 = solver_->solve_to(J2, coupling2, misfit2, du, target, false);
    report.iterations += r2.iterations;
    ++newton_solves_;
    if (!r2.ok) {
      last_solve_ = r2;
      gmres_failed_ = true;
      return false;
    }
  }
  return true;
}

InertialessStep::NewtonOutcome InertialessStep::try_implicit_step(double t0, double t1, double rate) {
  const Segment& seg = sim_->protocol_[sim_->seg_];
  const Vec3& x0 = sim_->flow_.stagnation_point;
  const double h = t1 - t0;
  const bool ctl = sim_->controlled();
  const bool midpoint = sim_->s_.overdamped.scheme == OverdampedScheme::midpoint;
  // The cell strain from the step's start to its time t (stress control: at the trial rate).
  auto strain_to = [&](double t) { return ctl ? rate * (t - t0) : seg.cell_strain(t) - seg.cell_strain(t0); };
  const ImposedFlow next = ctl ? sim_->controlled_flow(rate) : seg.oscillatory ? sim_->flow_at(t1) : sim_->flow_;
  const Mat3 affine = h == sim_->s_.dt && !seg.oscillatory && !ctl ? sim_->affine_step_
                                                              : matrix_exponential(strain_to(t1) * seg.gradient);
  // The Euler scheme's hydrodynamics at the step's start, with the step's flow.
  if (!midpoint) return solve_implicit_step(sim_->box_, ctl ? next : sim_->flow_, sim_->p_, h, next, affine, Mat3::identity());
  // The hydrodynamics at the midpoint, predicted with the state's velocities.
  const double th = t0 + 0.5 * h;
  const ImposedFlow half_flow = ctl ? next : seg.oscillatory ? sim_->flow_at(th) : sim_->flow_;
  const Mat3 half_affine = matrix_exponential(strain_to(th) * seg.gradient);
  half_ = sim_->p_;
  drift(half_, 0.5 * h, sim_->flow_.gradient, half_flow.gradient, half_affine, x0);
  const Box half_box(half_affine * sim_->box_.lattice());
  if (sim_->nl_.needs_rebuild(half_box, half_.position)) return NewtonOutcome::left_list;
  return solve_implicit_step(half_box, half_flow, half_, h, next, affine, half_affine);
}

double InertialessStep::trial_controlled_scalar() {
  // The stress the run measures after the step (measure()): every force at the trial's end.
  Particles p = trial_;
  ContactHistory springs = trial_springs_;
  sim_->check_force_report(compute_forces(trial_box_, trial_flow_, sim_->nl_.pairs(), sim_->s_.interactions, 0.0, p, springs, scratch_));
  const StressParts sigma = measure_stress(trial_box_, trial_flow_, p, sim_->nl_.pairs(), scratch_, springs, sim_->s_.interactions);
  return controlled_scalar(sim_->s_.control, sigma.total());
}

InertialessStep::NewtonOutcome InertialessStep::solve_controlled_step(double t0, double t1, double& rate) {
  // The rate whose step ends at the target (the stress measured after the step): secant
  // iterations on the rate, each a Newton solve of the step at that rate, kept within a
  // factor 1.5 of the last rate tried and, once rates on both sides of the target are
  // known, inside that bracket (bisecting when the secant leaves it). Nothing is carried
  // from step to step, so that a restart from a checkpoint takes the same iterates.
  const double target = sim_->s_.control.value;
  const double tol = std::max(sim_->s_.overdamped.tolerance, 1e-12) * std::abs(target);
  double g = rate;
  double below = 0.0, above = std::numeric_limits<double>::infinity();  // rates with S < and > target
  double g_prev = 0.0, s_prev = 0.0;
  for (int k = 0; k <= kMaxRateIterations; ++k) {
    const NewtonOutcome out = try_implicit_step(t0, t1, g);
    if (out != NewtonOutcome::converged) return out;
    const double value = trial_controlled_scalar();
    if (std::abs(value - target) <= tol) {
      rate = g;
      controlled_value_ = value;
      return NewtonOutcome::converged;
    }
    if (value < target) below = std::max(below, g);
    else above = std::min(above, g);
    // The slope: a secant through the last two rates, at the first the stress as if
    // proportional to the rate.
    const double slope = k == 0 ? value / g : (value - s_prev) / (g - g_prev);
    double next_g = slope > 0.0 ? g + (target - value) / slope : (value < target ? 1.5 * g : g / 1.5);
    next_g = std::clamp(next_g, g / 1.5, 1.5 * g);
    if (!(next_g > below && next_g < above))
      next_g = std::isfinite(above) && below > 0.0 ? 0.5 * (below + above) : (value < target ? 1.5 * g : g / 1.5);
    g_prev = g;
    s_prev = value;
    g = next_g;
  }
  return NewtonOutcome::not_converged;
}

bool InertialessStep::advance_implicit(double t0, double t1) {
  const Segment& seg = sim_->protocol_[sim_->seg_];
  const bool ctl = sim_->controlled();
  newton_failed_ = false;
  gmres_failed_ = false;
  double rate = sim_->rate_;
  for (int attempt = 0;; ++attempt) {
    const NewtonOutcome out = ctl ? solve_controlled_step(t0, t1, rate) : try_implicit_step(t0, t1, rate);
    if (out == NewtonOutcome::converged) break;
    if (out == NewtonOutcome::left_list && attempt == 0) {
      sim_->rebuild();  // a list for the current positions, then again
      continue;
    }
    newton_failed_ = out == NewtonOutcome::not_converged;
    return false;  // a shorter step
  }
  std::swap(sim_->p_, trial_);
  std::swap(sim_->history_, trial_springs_);
  sim_->flow_ = trial_flow_;
  if (ctl) {
    sim_->rate_ = rate;
    sim_->clock_time_ += t1 - t0;
    sim_->clock_strain_ += rate * (t1 - t0);
  }
  sim_->enter_cell(ctl ? sim_->clock_strain_ : seg.cell_strain(t1));
  // The state's velocities are those of the step: they balance its contact forces.
  sim_->evaluate_forces(0.0);
  mark_sliding_contacts(sim_->box_, sim_->p_, sim_->nl_.pairs(), sim_->s_.interactions.contact, sim_->history_);
  return true;
}

}  // namespace rheodem
