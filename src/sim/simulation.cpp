#include "sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "box/matrix_exponential.hpp"
#include "core/constants.hpp"
#include "state/wrap.hpp"
#include "integrate/velocity_verlet.hpp"
#include "config/config.hpp"
#include "config/derived.hpp"
#include "neighbours/spatial_order.hpp"
#include "overdamped/force_balance.hpp"

namespace rheodem {

SimulationSettings simulation_settings(const Config& c, double dt) {
  SimulationSettings s;
  s.flow = flow_kind(c.flow.type).value();
  s.rate = c.flow.rate;
  s.gradient = s.flow == FlowKind::general ? c.flow.gradient : preset_gradient(s.flow);
  if (c.protocol.empty())
    s.boundaries = resolve_boundaries(c.flow.boundaries, s.flow == FlowKind::shear, s.gradient);
  s.dt = dt;
  s.skin = c.neighbours.skin * c.system.radius;
  s.sort = c.neighbours.sort;
  s.max_overlap = c.run.max_overlap;
  s.interactions.lubrication = c.lubrication.enabled;
  s.interactions.contacts = c.contacts.enabled;
  s.interactions.eta_f = c.fluid.eta_f;
  s.interactions.lub.eta_f = c.fluid.eta_f;
  s.interactions.lub.h_cut = c.lubrication.h_cut * c.system.radius;
  s.interactions.lub.h_min = c.lubrication.h_min * c.system.radius;
  s.interactions.repulsion = c.repulsion.enabled;
  s.interactions.rep.f0 = c.repulsion.f0;
  s.interactions.rep.debye_length = c.repulsion.debye_length * c.system.radius;
  s.interactions.rep.h_cut = c.repulsion.h_cut * c.system.radius;
  s.interactions.contact.k_n = c.contacts.k_n;
  s.interactions.contact.k_t = c.contacts.kt_over_kn * c.contacts.k_n;
  s.interactions.contact.mu = c.contacts.mu;
  s.interactions.contact.gamma_n = c.contacts.dashpot_n;
  s.interactions.contact.gamma_t = c.contacts.dashpot_t;
  s.interactions.contact.k_r = c.contacts.kr_over_kn * c.contacts.k_n;
  s.interactions.contact.mu_r = c.contacts.mu_roll;
  s.integrator = integrator_kind(c.run.integrator).value();
  s.overdamped.scheme = c.overdamped.scheme == "euler" ? OverdampedScheme::euler : OverdampedScheme::midpoint;
  s.overdamped.solver = c.overdamped.solver == "cholmod" ? SolverKind::cholmod : SolverKind::pcg;
  s.overdamped.tolerance = c.overdamped.tolerance;
  s.overdamped.implicit_springs = c.overdamped.springs != "explicit";
  s.overdamped.exact_springs = c.overdamped.springs == "exact";
  s.overdamped.max_displacement = c.overdamped.max_displacement * c.system.radius;
  s.control.control = flow_control(c.flow.control).value();
  s.control.value = s.control.control == FlowControl::pressure ? c.flow.pressure : c.flow.stress;
  s.control.flow = s.flow;
  s.control.unit_strain_rate = symmetric_part(s.gradient);
  s.strain_step = c.overdamped.strain_step;
  if (!s.overdamped.implicit_springs && c.contacts.enabled)  // explicit springs bound dt: derive()'s bound
    s.max_dt = c.overdamped.explicit_fraction * derive(c).relaxation_time;
  for (const Config::Segment& cs : c.protocol) {
    Segment seg;
    seg.flow = flow_kind(cs.flow).value();
    seg.gradient = seg.flow == FlowKind::general ? cs.gradient : preset_gradient(seg.flow);
    seg.rate = cs.rate;
    seg.strain = cs.strain;
    seg.boundaries = resolve_boundaries(cs.boundaries, seg.flow == FlowKind::shear, seg.gradient);
    seg.oscillatory = cs.oscillatory;
    seg.amplitude = cs.amplitude;
    seg.frequency = cs.frequency;
    s.protocol.push_back(seg);
  }
  if (!s.protocol.empty()) {
    const Segment& first = s.protocol.front();
    s.flow = first.flow;
    s.gradient = first.gradient;
    s.rate = first.rate;
    s.boundaries = first.boundaries;
  }
  return s;
}

namespace {
// Pairs interact up to the farthest reach of the laws in use (at contact if only contacts).
double interaction_range(const SimulationSettings& s) { return reach_beyond_contact(s.interactions); }

std::unique_ptr<ResistanceSolver> make_solver(const SimulationSettings& s) {
  if (s.integrator != Integrator::overdamped) return nullptr;
  return std::make_unique<ResistanceSolver>(s.overdamped.solver, s.overdamped.tolerance);
}

}  // namespace

void Simulation::init_protocol(const Mat3& initial_lattice) {
  protocol_ = s_.protocol;
  if (protocol_.empty()) {
    Segment g;
    g.flow = s_.flow;
    g.gradient = s_.gradient;
    g.rate = s_.rate;
    g.boundaries = s_.boundaries;
    protocol_.push_back(g);
  }
  begins_ = rheodem::segment_begins(protocol_, s_.dt);
  segment_cells_ = segment_start_cells(protocol_, begins_, initial_lattice, s_.dt);
  segment_offsets_.assign(1, 0.0);
  for (std::size_t k = 0; k + 1 < segment_cells_.size(); ++k)
    segment_offsets_.push_back(segment_offsets_[k] +
                               protocol_[k].rate * (double(begins_[k + 1] - begins_[k]) * s_.dt));
  seg_ = segment_of(begins_, step_);
  flow_ = controlled() ? controlled_flow(rate_) : flow_at(segment_time(step_));
  affine_step_ = matrix_exponential(s_.dt * flow_.gradient);
  enter_segment_law();
}

double Simulation::strain() const {
  if (controlled()) return clock_strain_;
  return segment_offsets_[seg_] + protocol_[seg_].rate * segment_time(step_);
}

double Simulation::cell_strain_now() const {
  return controlled() ? clock_strain_ : protocol_[seg_].cell_strain(segment_time(step_));
}

ImposedFlow Simulation::controlled_flow(double rate) const {
  ImposedFlow f = ImposedFlow::from_gradient(rate * protocol_[seg_].gradient, rate);
  f.stagnation_point = s_.stagnation_point;
  return f;
}

long Simulation::steps_to_strain(double strain) const {
  for (std::size_t k = 0; k + 1 < begins_.size(); ++k) {
    const double end = k + 1 < segment_offsets_.size() ? segment_offsets_[k + 1] : std::numeric_limits<double>::infinity();
    if (strain < end)
      return begins_[k] + long(std::floor((strain - segment_offsets_[k]) / (protocol_[k].rate * s_.dt)));
  }
  return begins_.back();
}

ImposedFlow Simulation::flow_with_rate(double rate) const {
  const Segment& seg = protocol_[seg_];
  ImposedFlow f = ImposedFlow::from_gradient(rate * seg.gradient, seg.rate);
  f.stagnation_point = s_.stagnation_point;
  return f;
}

ImposedFlow Simulation::nominal_flow() const { return flow_with_rate(protocol_[seg_].rate); }

ImposedFlow Simulation::flow_at(double tau) const { return flow_with_rate(protocol_[seg_].rate_at(tau)); }

void Simulation::enter_segment_law() {
  deformation_ = segment_deformation(protocol_, seg_, segment_cells_[seg_]);
  const CellState cell = deformation_->cell_at(cell_strain_now());
  box_ = cell.box;
  epoch_ = cell.epoch;
}

Simulation::Simulation(const SimulationSettings& s, Particles particles, const Box& initial_box)
    : s_(s), p_(std::move(particles)), nl_(interaction_range(s), s.skin), solver_(make_solver(s)),
      last_dt_(s.dt), rate_(s.rate), initial_lattice_(initial_box.lattice()) {
  init_protocol(initial_lattice_);
  for (std::size_t i = 0; i < p_.size(); ++i) {
    p_.velocity[i] = flow_.velocity(p_.position[i]);
    p_.angular_velocity[i] = flow_.angular_velocity;
  }
  rebuild(/*remap=*/true);  // the law's basis at strain 0 may differ from the packing's
  initial_forces();  // forces of the initial state; springs do not advance
}

Simulation::Simulation(const SimulationSettings& s, const SimulationSnapshot& snap)
    : s_(s), step_(snap.step), p_(snap.particles), nl_(interaction_range(s), s.skin), solver_(make_solver(s)),
      clock_time_(snap.time), clock_strain_(snap.strain), last_dt_(snap.dt), rate_(snap.rate),
      initial_lattice_(snap.initial_lattice) {
  if (controlled() && !(snap.dt > 0.0))
    throw std::runtime_error("checkpoint holds no stress-controlled clock (written by a rate-controlled run)");
  init_protocol(initial_lattice_);
  // Rebuilding from the positions of the last build reproduces its pair order exactly.
  nl_.build(Box(snap.reference_lattice), snap.reference_positions, p_.radius);
  if (restore_contacts(nl_.pairs(), snap.contacts, p_.index_of_id(), history_) != 0)
    throw std::runtime_error("checkpoint is inconsistent: a stored contact has no listed pair");
  buffers_.resize(nl_.pairs().size());
  nl_builds_offset_ = snap.neighbour_builds - nl_.builds();
}

namespace {
// U - Gamma_old y becomes U - Gamma_new y (the velocity relative to the flow is kept).
void change_flow(Particles& p, const Mat3& old_gradient, const Vec3& old_x0, const ImposedFlow& flow) {
  for (std::size_t i = 0; i < p.size(); ++i)
    p.velocity[i] += flow.velocity(p.position[i]) - old_gradient * (p.position[i] - old_x0);
}
}  // namespace

Simulation Simulation::continue_in_new_flow(const SimulationSettings& s,
                                            const SimulationSnapshot& snap) {
  SimulationSnapshot start = snap;
  start.step = 0;
  start.initial_lattice = snap.lattice;
  // Build the list in the cell as it is now, then carry the springs over.
  Simulation sim(s, start, /*fresh_list=*/true);
  return sim;
}

Simulation::Simulation(const SimulationSettings& s, const SimulationSnapshot& snap, bool)
    : s_(s), p_(snap.particles), nl_(interaction_range(s), s.skin), solver_(make_solver(s)),
      last_dt_(s.dt), rate_(s.rate), initial_lattice_(snap.initial_lattice) {
  init_protocol(initial_lattice_);
  change_flow(p_, snap.velocity_gradient, Vec3{}, flow_);
  rebuild(/*remap=*/true);
  if (restore_contacts(nl_.pairs(), snap.contacts, p_.index_of_id(), history_) != 0)
    throw std::runtime_error("a contact of the previous run has no listed pair in the new run");
  initial_forces();
}

void Simulation::begin_segment(int k) {
  const Mat3 old_gradient = flow_.gradient;
  const Vec3 old_x0 = flow_.stagnation_point;
  seg_ = k;
  flow_ = flow_at(0.0);
  affine_step_ = matrix_exponential(s_.dt * flow_.gradient);
  change_flow(p_, old_gradient, old_x0, flow_);
  enter_segment_law();
  rebuild(/*remap=*/true);
  initial_forces();
}

void Simulation::rebuild(bool remap) {
  const WrapReport w = wrap_particles(box_, flow_.gradient, p_);
  if (w.non_finite >= 0) {
    std::ostringstream msg;
    msg << "non-finite position of particle " << p_.id[w.non_finite] + 1 << " at step " << step_
        << " (strain " << strain() << ")";
    throw SimulationError(msg.str(), step_);
  }
  // Between remaps a particle crosses at most one face per rebuild; after a change of
  // basis (compact cells of equal volume) it lies at most a few cells out.
  if (w.largest_image > (remap ? 4 : 1)) {
    std::ostringstream msg;
    msg << "particle " << p_.id[w.farthest] + 1 << " escaped the periodic cell at step " << step_
        << " (strain " << strain() << "): it moved " << w.largest_image
        << " cell lengths since the last neighbour build";
    throw SimulationError(msg.str(), step_);
  }
  std::vector<int> new_index;  // storage index now of the particle at each old index
  if (s_.sort) {
    const std::vector<int> order = spatial_order(box_, p_.position, nl_.cell_size(p_.radius));
    p_.permute(order);
    new_index = inverse_permutation(order);
  }
  // Peak memory: the per-pair force buffers are rebuilt from scratch after the list, so
  // release them first; the old history is moved, not copied.
  buffers_ = PairBuffers{};
  const PairList old = nl_.pairs();
  const ContactHistory old_history = std::move(history_);
  nl_.build(box_, p_.position, p_.radius);
  if (old.first.empty()) history_.resize(nl_.pairs().size());
  else history_ = transfer_history(old, old_history, nl_.pairs(), new_index);
  buffers_.resize(nl_.pairs().size());
}

void Simulation::check_force_report(const ForceReport& r) {
  last_overlap_ = r.max_overlap;
  if (!r.finite) {
    std::ostringstream msg;
    msg << "non-finite force or torque on particle " << p_.id[r.first_bad] + 1 << " at step " << step_
        << " (strain " << strain() << ")";
    throw SimulationError(msg.str(), step_);
  }
  if (r.max_overlap > s_.max_overlap) {
    const int q = largest_overlap_pair(box_, p_, nl_.pairs());
    std::ostringstream msg;
    msg << "overlap of " << r.max_overlap << " of the smaller radius exceeds run.max_overlap = "
        << s_.max_overlap << " at step " << step_ << " (strain " << strain() << ")";
    if (q >= 0)
      msg << " between particles " << p_.id[nl_.pairs().owner(q)] + 1 << " and "
          << p_.id[nl_.pairs().partner[q]] + 1;
    msg << "; the time step or the stiffness is too small for this rate";
    throw SimulationError(msg.str(), step_);
  }
}

void Simulation::evaluate_forces(double spring_dt) {
  // (The inertialess step keeps them always: its sub-steps' evaluations come before the step
  // counts, and the stores are nothing beside its solves.)
  buffers_.keep_lubrication_forces = s_.integrator != Integrator::verlet || !(strain() < keep_stress_from_);
  check_force_report(
      compute_forces(box_, flow_, nl_.pairs(), s_.interactions, spring_dt, p_, history_, buffers_));
}

double Simulation::implicit_dt(double h) const {
  return s_.overdamped.scheme == OverdampedScheme::midpoint ? 0.5 * h : h;
}

void Simulation::initial_forces() {
  if (s_.integrator == Integrator::verlet) evaluate_forces(0.0);
  // With exact springs the state's velocities balance its own contact forces (as after
  // every step), and a stress-controlled run's rate gives the target exactly.
  else settle(s_.overdamped.exact_springs ? 0.0 : implicit_dt(s_.dt));
}

void Simulation::solve_velocities(const Box& box, const ImposedFlow& flow, Particles& p, const ContactHistory& h,
                                  double implicit_dt) {
  last_solve_ = solve_force_balance(box, flow, nl_.pairs(), s_.interactions.lubrication, s_.interactions.lub,
                                    implicit_contacts(implicit_dt, &h), p, *solver_);
  check_solve();
}

ImplicitContacts Simulation::implicit_contacts(double dt, const ContactHistory* h) const {
  ImplicitContacts ic;
  if (!s_.interactions.contacts) return ic;
  ic.params = s_.interactions.contact;
  ic.history = h;
  if (s_.overdamped.implicit_springs && dt > 0.0) ic.dt = dt;
  return ic;
}

void Simulation::check_solve() const {
  if (last_solve_.ok) return;
  std::ostringstream msg;
  msg << "the force balance could not be solved at step " << step_ << " (strain " << strain() << "): "
      << (s_.overdamped.solver == SolverKind::cholmod && last_solve_.iterations == 0
              ? "the Cholesky factorisation failed (the resistance matrix is not positive definite)"
          : last_solve_.iterations == 0
              ? "the incomplete Cholesky preconditioner could not be factorised, even with its diagonal doubled"
          : last_solve_.gmres
              ? "GMRES (the Newton iterations' nonsymmetric solve, with sliding contacts) did not reach "
                "overdamped.tolerance"
              : "the conjugate gradient did not reach overdamped.tolerance")
      << "; residual " << last_solve_.residual;
  throw SimulationError(msg.str(), step_);
}

void Simulation::solve_controlled(const Box& box, ImposedFlow& flow, Particles& p, const ContactHistory& h,
                                  double implicit_dt, const Mat3& contact_stress) {
  const ImplicitContacts ic = implicit_contacts(implicit_dt, &h);
  // The balance at the current rate g0 and the response per unit rate: V(g) = V(g0) + (g - g0) u_1.
  const double g0 = rate_;
  const ImposedFlow unit = controlled_flow(1.0);
  Eigen::VectorXd u1;
  flow = controlled_flow(g0);
  last_solve_ = solve_force_balance_with_rate_response(box, flow, unit, nl_.pairs(), s_.interactions.lubrication,
                                                       s_.interactions.lub, ic, p, *solver_, u1);
  check_solve();
  // The stress at g0 and per unit rate (stress_control.hpp).
  const double eta_f = s_.interactions.eta_f;
  const bool lub = s_.interactions.lubrication;
  const Mat3 at_g0 = fluid_stress(flow, eta_f) + einstein_stress(box, flow, p, eta_f) + contact_stress +
                     linear_pair_stress(box, flow, p, nl_.pairs(), lub, s_.interactions.lub, ic);
  response_ = p;
  for (std::size_t i = 0; i < p.size(); ++i) {
    response_.velocity[i] = unit.velocity(p.position[i]) + Vec3{u1(6 * i), u1(6 * i + 1), u1(6 * i + 2)};
    response_.angular_velocity[i] = unit.angular_velocity + Vec3{u1(6 * i + 3), u1(6 * i + 4), u1(6 * i + 5)};
  }
  const Mat3 per_rate = fluid_stress(unit, eta_f) + einstein_stress(box, unit, p, eta_f) +
                        linear_pair_stress(box, unit, response_, nl_.pairs(), lub, s_.interactions.lub, ic);
  const double s0 = controlled_scalar(s_.control, at_g0), s1 = controlled_scalar(s_.control, per_rate);
  const double g = g0 + (s_.control.value - s0) / s1;
  if (!std::isfinite(g)) {
    std::ostringstream msg;
    msg << "no rate holds flow." << flow_control_name(s_.control.control) << " = " << s_.control.value
        << " at step " << step_ << " (strain " << strain() << "): the stress does not respond to the rate ("
        << s1 << " per unit rate)";
    throw SimulationError(msg.str(), step_);
  }
  const double dg = g - g0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] += dg * response_.velocity[i];
    p.angular_velocity[i] += dg * response_.angular_velocity[i];
  }
  rate_ = g;
  flow = controlled_flow(g);
  controlled_value_ = s0 + dg * s1;
}

void Simulation::settle(double implicit_dt) {
  const InteractionSettings contact = non_hydrodynamic(s_.interactions);
  check_force_report(compute_forces(box_, flow_, nl_.pairs(), contact, 0.0, p_, history_, scratch_));
  if (controlled())
    solve_controlled(box_, flow_, p_, history_, implicit_dt,
                     measure_stress(box_, flow_, p_, nl_.pairs(), scratch_, history_, contact).non_hydrodynamic());
  else
    solve_velocities(box_, flow_, p_, history_, implicit_dt);
  evaluate_forces(0.0);
  mark_sliding_contacts(box_, p_, nl_.pairs(), s_.interactions.contact, history_);
}

void Simulation::step(bool defer_last_kick) {
  if (seg_ + 1 < int(protocol_.size()) && step_ == begins_[seg_ + 1]) {
    finish_step();  // (with the old segment's flow)
    begin_segment(seg_ + 1);
  }
  if (s_.integrator == Integrator::verlet) step_verlet(defer_last_kick);
  else step_overdamped();
}

void Simulation::finish_step() {
  if (!kick_pending_) return;
  kick(p_, 0.5 * s_.dt, flow_.gradient, flow_.stagnation_point);
  kick_pending_ = false;
}

void Simulation::refuse_if_unfinished(const char* what) const {
  if (kick_pending_)
    throw std::logic_error(std::string("Simulation::") + what +
                           ": the last step's half-kick is deferred; call finish_step() first");
}

void Simulation::step_verlet(bool defer_last_kick) {
  const Segment& seg = protocol_[seg_];
  const double half = 0.5 * s_.dt;
  const Vec3& x0 = flow_.stagnation_point;
  if (kick_pending_) {
    // The last step's half-kick, this step's and its drift in one pass (a deferred kick
    // implies a steady flow, and a new segment has finished it first).
    kick_kick_drift(p_, half, s_.dt, flow_.gradient, affine_step_, x0);
    kick_pending_ = false;
    ++step_;
  } else if (!seg.oscillatory) {
    kick(p_, half, flow_.gradient, x0);
    drift(p_, s_.dt, flow_.gradient, affine_step_, x0);
    ++step_;
  } else {
    kick(p_, half, flow_.gradient, x0);
    // The gradient changes within the step: the affine part follows the exact cell
    // strain increment, and U is re-formed with the gradient at the step's end.
    const double t0 = segment_time(step_), t1 = segment_time(step_ + 1);
    const ImposedFlow next = flow_at(t1);
    const Mat3 affine = matrix_exponential((seg.cell_strain(t1) - seg.cell_strain(t0)) * seg.gradient);
    drift(p_, s_.dt, flow_.gradient, next.gradient, affine, x0);
    ++step_;
    flow_ = next;
  }
  enter_cell(seg.cell_strain(segment_time(step_)));
  evaluate_forces(s_.dt);
  if (defer_last_kick && !seg.oscillatory) kick_pending_ = true;
  else kick(p_, half, flow_.gradient, x0);
}

bool Simulation::midpoint_velocities(double h, const Mat3& half_affine, ImposedFlow& half_flow,
                                     Particles& half, ContactHistory& springs) {
  const double half_h = 0.5 * h;
  const InteractionSettings contact = non_hydrodynamic(s_.interactions);
  half = p_;
  springs = history_;
  // Predictor: springs and positions over half the step with the velocities of its start.
  compute_forces(box_, flow_, nl_.pairs(), contact, half_h, half, springs, scratch_);
  drift(half, half_h, flow_.gradient, half_flow.gradient, half_affine, flow_.stagnation_point);
  // The cell deformed affinely over the half step, in the list's basis (no remap).
  const Box half_box(half_affine * box_.lattice());
  if (nl_.needs_rebuild(half_box, half.position)) return false;
  check_force_report(compute_forces(half_box, half_flow, nl_.pairs(), contact, 0.0, half, springs, scratch_));
  // Corrector: hydrodynamics at the midpoint; contact springs taken implicitly over the
  // whole step from its start (backward Euler, scheme.hpp), so their forces at the
  // midpoint lose the growth the predictor gave them.
  const bool implicit = s_.overdamped.implicit_springs && s_.interactions.contacts;
  // Stress control holds the stress of the same contact forces: the midpoint's, less the
  // predictor's growth when springs are implicit.
  Mat3 contact_stress;
  if (controlled()) {
    contact_stress =
        measure_stress(half_box, half_flow, half, nl_.pairs(), scratch_, springs, contact).non_hydrodynamic();
    if (implicit)
      contact_stress -= linear_pair_stress(half_box, half_flow, half, nl_.pairs(), false, s_.interactions.lub,
                                           implicit_contacts(half_h, &springs).springs_only());
  }
  if (implicit) subtract_contact_growth(half_box, half_flow, nl_.pairs(), springs, half_h, s_.interactions.contact, half);
  const double corrector_dt = implicit ? h : 0.0;
  if (controlled()) solve_controlled(half_box, half_flow, half, springs, corrector_dt, contact_stress);
  else solve_velocities(half_box, half_flow, half, springs, corrector_dt);
  // The springs over the whole step with the midpoint velocities, at the midpoint geometry.
  springs = history_;
  compute_forces(half_box, half_flow, nl_.pairs(), contact, h, half, springs, scratch_);
  return true;
}

int Simulation::substeps(double span) const {
  if (!(s_.overdamped.max_displacement > 0.0)) return 1;
  double fastest = 0.0;  // largest velocity relative to the flow
  for (std::size_t i = 0; i < p_.size(); ++i)
    fastest = std::max(fastest, norm(p_.velocity[i] - flow_.velocity(p_.position[i])));
  const double n = std::ceil(fastest * span / s_.overdamped.max_displacement - 1e-12);
  return !(n <= double(kMaxSubsteps)) ? kMaxSubsteps + 1 : std::max(1, int(n));  // NaN: too many
}

void Simulation::step_overdamped() {
  // Sub-steps are chosen afresh before each one from the velocities then (a contact that
  // forms within a step speeds particles up), and halved when a midpoint's half step
  // would leave the neighbour list.
  double start = segment_time(step_), end = segment_time(step_ + 1);
  if (controlled()) {
    // The step follows the rate solved at this state (stress_control.hpp).
    if (!(rate_ > 0.0)) {
      std::ostringstream msg;
      msg << "the flow arrested at step " << step_ << " (strain " << strain() << "): the rate that holds flow."
          << flow_control_name(s_.control.control) << " = " << s_.control.value << " is " << rate_
          << " (the contacts alone carry that stress: the suspension is jammed at it)";
      throw SimulationError(msg.str(), step_);
    }
    start = 0.0;
    end = std::min({s_.strain_step / rate_, kMaxStepGrowth * last_dt_, s_.max_dt});
  }
  double t = start;
  int taken = 0, halvings = 0;
  newton_solves_ = 0;
  while (t < end) {
    const int n = std::max(substeps(end - t), 1 << halvings);
    const double t1 = n == 1 ? end : t + (end - t) / n;
    if (taken + n > kMaxSubsteps) {
      std::ostringstream msg;
      msg << "step " << step_ << " (strain " << strain() << ") needs more than " << kMaxSubsteps << " sub-steps";
      if (newton_failed_)
        msg << ": the implicit springs' Newton iterations did not reach overdamped.tolerance in "
            << kMaxNewtonIterations << " solves even in sub-steps of 1/" << n << " of the step";
      else
        msg << " of overdamped.max_displacement: particles move too fast relative to the flow (an unstable state?)";
      throw SimulationError(msg.str(), step_);
    }
    if (!advance_overdamped(t, t1)) {
      ++halvings;
      continue;
    }
    halvings = 0;
    t = t1;
    ++taken;
  }
  last_substeps_ = taken;
  if (controlled()) last_dt_ = end - start;
  ++step_;
}

bool Simulation::advance_overdamped(double t0, double t1) {
  if (s_.overdamped.exact_springs && s_.overdamped.implicit_springs &&
      (s_.interactions.contacts || s_.interactions.repulsion))
    return advance_implicit(t0, t1);
  const Segment& seg = protocol_[seg_];
  const Vec3& x0 = flow_.stagnation_point;
  const double h = t1 - t0;
  const bool ctl = controlled();
  // The cell strain over a time s from the step's start at the rate of the flow now (stress
  // control: the rate solved there; the midpoint's replaces it below).
  auto strain_over = [&](double s0, double s1) {
    return ctl ? rate_ * (s1 - s0) : seg.cell_strain(s1) - seg.cell_strain(s0);
  };
  ImposedFlow next = seg.oscillatory ? flow_at(t1) : flow_;
  Mat3 affine = h == s_.dt && !seg.oscillatory && !ctl ? affine_step_
                                                        : matrix_exponential(strain_over(t0, t1) * seg.gradient);
  double step_strain = strain_over(t0, t1);
  const bool midpoint = s_.overdamped.scheme == OverdampedScheme::midpoint;
  if (!midpoint) {
    // The springs over the step with the velocities that balance the forces at its start.
    compute_forces(box_, flow_, nl_.pairs(), non_hydrodynamic(s_.interactions), h, p_, history_, scratch_);
  } else {
    const double th = t0 + 0.5 * h;
    ImposedFlow half_flow = seg.oscillatory ? flow_at(th) : flow_;
    Mat3 half_affine = matrix_exponential(strain_over(t0, th) * seg.gradient);
    Particles& half = half_;
    if (!midpoint_velocities(h, half_affine, half_flow, half, half_springs_)) {
      rebuild();  // a list for the current positions, then the predictor again
      if (!midpoint_velocities(h, half_affine, half_flow, half, half_springs_)) return false;  // a shorter step
    }
    if (ctl) {
      // The step runs at the midpoint's rate (the exponential midpoint rule with its gradient).
      step_strain = rate_ * h;
      affine = matrix_exponential(step_strain * seg.gradient);
      half_affine = matrix_exponential((0.5 * step_strain) * seg.gradient);
      next = half_flow;
    }
    std::swap(history_, half_springs_);
    // The drift below moves y -> exp(Gamma h) y + h u with u = U - Gamma y: give it the
    // midpoint's velocity relative to the flow, carried to the step's end by the affine
    // half step (the exponential midpoint rule, y' = Gamma y + u; without that factor
    // the scheme is only first order).
    for (std::size_t i = 0; i < p_.size(); ++i) {
      p_.velocity[i] = half_affine * (half.velocity[i] - half_flow.gradient * (half.position[i] - x0)) +
                       flow_.gradient * (p_.position[i] - x0);
      p_.angular_velocity[i] = half.angular_velocity[i];
    }
  }
  drift(p_, h, flow_.gradient, next.gradient, affine, x0);
  flow_ = next;
  if (ctl) {
    clock_time_ += h;
    clock_strain_ += step_strain;
  }
  enter_cell(ctl ? clock_strain_ : seg.cell_strain(t1));
  settle(implicit_dt(h));
  return true;
}

void Simulation::enter_cell(double cell_strain) {
  CellState cell = deformation_->cell_at(cell_strain);
  box_ = cell.box;
  const bool remap = !(cell.epoch == epoch_);
  if (remap || nl_.needs_rebuild(box_, p_.position)) {
    epoch_ = cell.epoch;
    rebuild(remap);
  }
}

Sample Simulation::measure() const {
  refuse_if_unfinished("measure");
  Sample m;
  m.step = step_;
  m.strain = strain();
  m.time = time();
  const Segment& seg = protocol_[seg_];
  m.segment = seg_;
  m.segment_strain = cell_strain_now();
  m.rate = controlled() ? rate_ : seg.rate_at(segment_time(step_));
  m.stress =
      measure_stress(box_, flow_, p_, nl_.pairs(), buffers_, history_, s_.interactions);
  // Viscosity and scalar fabric with the segment's nominal rate (the peak rate of an
  // oscillation: there eta_rel is the stress over eta_f gamma0 omega; stress control: the
  // rate solved at this state).
  const double rate = controlled() ? rate_ : seg.rate;
  const Mat3 nominal = symmetric_part(rate * seg.gradient);
  m.flow = flow_observables(seg.flow, symmetric_part(m.stress.total()), nominal, rate, s_.interactions.eta_f);
  m.contacts = measure_contacts(box_, p_, nl_.pairs(), history_);
  m.scalar_fabric = scalar_component(seg.flow, m.contacts.fabric, nominal);
  m.lattice = box_.lattice();
  return m;
}

SimulationSnapshot Simulation::snapshot() const {
  refuse_if_unfinished("snapshot");
  SimulationSnapshot s;
  s.particles = p_;
  s.initial_lattice = initial_lattice_;
  s.lattice = box_.lattice();
  s.velocity_gradient = flow_.gradient;
  s.step = step_;
  s.reference_positions = nl_.reference_positions();
  s.reference_lattice = nl_.reference_box().lattice();
  s.neighbour_builds = nl_.builds() + nl_builds_offset_;
  s.contacts = stored_contacts(nl_.pairs(), history_, p_.id);
  if (controlled()) {
    s.time = clock_time_;
    s.strain = clock_strain_;
    s.dt = last_dt_;
    s.rate = rate_;
  }
  return s;
}

}  // namespace rheodem
