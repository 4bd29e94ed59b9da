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
#include "sim/inertialess_step.hpp"
#include "sim/verlet_step.hpp"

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
  s.interactions = interaction_settings(c);
  s.integrator = integrator_kind(c.run.integrator).value();
  s.overdamped.scheme = c.overdamped.scheme == "euler" ? OverdampedScheme::euler : OverdampedScheme::midpoint;
  s.overdamped.solver = c.overdamped.solver == "cholmod" ? SolverKind::cholmod : SolverKind::pcg;
  s.overdamped.tolerance = c.overdamped.tolerance;
  s.overdamped.implicit_springs = c.overdamped.springs != "explicit";
  s.overdamped.exact_springs = c.overdamped.springs == "exact";
  s.overdamped.max_displacement = c.overdamped.max_displacement * c.system.radius;
  if (friction_sub_steps_act(c)) s.overdamped.friction_strain_step = c.overdamped.friction_strain_step;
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

std::unique_ptr<StepIntegrator> make_integrator(const SimulationSettings& s) {
  if (s.integrator == Integrator::overdamped) return std::make_unique<InertialessStep>(s);
  return std::make_unique<VerletStep>();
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
    : s_(s), p_(std::move(particles)), nl_(interaction_range(s), s.skin), integrator_(make_integrator(s)),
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
    : s_(s), step_(snap.step), p_(snap.particles), nl_(interaction_range(s), s.skin), integrator_(make_integrator(s)),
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
    : s_(s), p_(snap.particles), nl_(interaction_range(s), s.skin), integrator_(make_integrator(s)),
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


void Simulation::initial_forces() { integrator_->initial_forces(*this); }

const InertialessStep& Simulation::inertialess() const {
  const auto* step = dynamic_cast<const InertialessStep*>(integrator_.get());
  if (step == nullptr)
    throw std::logic_error("Simulation::inertialess: this run integrates with velocity-Verlet, not without inertia");
  return *step;
}






void Simulation::step(bool defer_last_kick) {
  if (seg_ + 1 < int(protocol_.size()) && step_ == begins_[seg_ + 1]) {
    finish_step();  // (with the old segment's flow)
    begin_segment(seg_ + 1);
  }
  integrator_->step(*this, defer_last_kick);
}

void Simulation::finish_step() { integrator_->finish_step(*this); }

void Simulation::refuse_if_unfinished(const char* what) const {
  if (integrator_->step_unfinished())
    throw std::logic_error(std::string("Simulation::") + what +
                           ": the last step's half-kick is deferred; call finish_step() first");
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
