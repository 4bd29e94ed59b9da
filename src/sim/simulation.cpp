#include "sim/simulation.hpp"

#include <sstream>

#include "box/matrix_exponential.hpp"
#include "box/wrap.hpp"
#include "integrate/velocity_verlet.hpp"
#include "io/config.hpp"
#include "neighbours/spatial_order.hpp"

namespace rheodem {

SimulationSettings simulation_settings(const Config& c, double dt) {
  SimulationSettings s;
  s.flow = flow_kind(c.flow.type).value();
  s.rate = c.flow.rate;
  s.gradient = s.flow == FlowKind::general ? c.flow.gradient : preset_gradient(s.flow);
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
  s.interactions.contact.k_n = c.contacts.k_n;
  s.interactions.contact.k_t = c.contacts.kt_over_kn * c.contacts.k_n;
  s.interactions.contact.mu = c.contacts.mu;
  return s;
}

namespace {
ImposedFlow imposed_flow(const SimulationSettings& s) {
  ImposedFlow f = ImposedFlow::from_gradient(s.rate * s.gradient, s.rate);
  f.stagnation_point = s.stagnation_point;
  return f;
}
std::unique_ptr<Deformation> deformation_for(const SimulationSettings& s, const Box& initial) {
  return make_deformation(s.boundaries, initial, s.gradient);
}
// Pairs interact up to the lubrication cutoff, or at contact when lubrication is off.
double interaction_range(const SimulationSettings& s) {
  return s.interactions.lubrication ? s.interactions.lub.h_cut : 0.0;
}
}  // namespace

Simulation::Simulation(const SimulationSettings& s, Particles particles, const Box& initial_box)
    : s_(s),
      flow_(imposed_flow(s)),
      affine_step_(matrix_exponential(s.dt * flow_.gradient)),
      deformation_(deformation_for(s, initial_box)),
      box_(deformation_->box_at(0.0)),
      epoch_(deformation_->epoch_at(0.0)),
      p_(std::move(particles)),
      nl_(interaction_range(s), s.skin),
      initial_lattice_(initial_box.lattice()) {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    p_.velocity[i] = flow_.velocity(p_.position[i]);
    p_.angular_velocity[i] = flow_.angular_velocity;
  }
  rebuild(/*remap=*/true);  // the law's basis at strain 0 may differ from the packing's
  evaluate_forces(0.0);  // forces of the initial state; springs do not advance
}

Simulation::Simulation(const SimulationSettings& s, const SimulationSnapshot& snap)
    : s_(s),
      flow_(imposed_flow(s)),
      affine_step_(matrix_exponential(s.dt * flow_.gradient)),
      deformation_(deformation_for(s, Box(snap.initial_lattice))),
      step_(snap.step),
      p_(snap.particles),
      nl_(interaction_range(s), s.skin),
      initial_lattice_(snap.initial_lattice) {
  const CellState cell = deformation_->cell_at(strain());
  box_ = cell.box;
  epoch_ = cell.epoch;
  // Rebuilding from the positions of the last build reproduces its pair order exactly.
  nl_.build(Box(snap.reference_lattice), snap.reference_positions, p_.radius);
  if (restore_contacts(nl_.pairs(), snap.contacts, p_.index_of_id(), history_) != 0)
    throw std::runtime_error("checkpoint is inconsistent: a stored contact has no listed pair");
  buffers_.resize(nl_.pairs().size());
  nl_builds_offset_ = snap.neighbour_builds - nl_.builds();
}

Simulation Simulation::continue_in_new_flow(const SimulationSettings& s,
                                            const SimulationSnapshot& snap) {
  Particles p = snap.particles;
  const ImposedFlow flow = imposed_flow(s);
  for (std::size_t i = 0; i < p.size(); ++i)
    p.velocity[i] += flow.velocity(p.position[i]) - snap.velocity_gradient * p.position[i];
  SimulationSnapshot start = snap;
  start.particles = std::move(p);
  start.step = 0;
  start.initial_lattice = snap.lattice;
  // Build the list in the cell as it is now, then carry the springs over.
  Simulation sim(s, start, /*fresh_list=*/true);
  return sim;
}

Simulation::Simulation(const SimulationSettings& s, const SimulationSnapshot& snap, bool)
    : s_(s),
      flow_(imposed_flow(s)),
      affine_step_(matrix_exponential(s.dt * flow_.gradient)),
      deformation_(deformation_for(s, Box(snap.initial_lattice))),
      box_(deformation_->box_at(0.0)),
      epoch_(deformation_->epoch_at(0.0)),
      p_(snap.particles),
      nl_(interaction_range(s), s.skin),
      initial_lattice_(snap.initial_lattice) {
  rebuild(/*remap=*/true);
  if (restore_contacts(nl_.pairs(), snap.contacts, p_.index_of_id(), history_) != 0)
    throw std::runtime_error("a contact of the previous run has no listed pair in the new run");
  evaluate_forces(0.0);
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

void Simulation::evaluate_forces(double spring_dt) {
  const ForceReport r =
      compute_forces(box_, flow_, nl_.pairs(), s_.interactions, spring_dt, p_, history_, buffers_);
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

void Simulation::step() {
  const double half = 0.5 * s_.dt;
  const Vec3& x0 = flow_.stagnation_point;
  kick(p_, half, flow_.gradient, x0);
  drift(p_, s_.dt, flow_.gradient, affine_step_, x0);
  ++step_;
  CellState cell = deformation_->cell_at(strain());
  box_ = cell.box;
  const bool remap = !(cell.epoch == epoch_);
  if (remap || nl_.needs_rebuild(box_, p_.position)) {
    epoch_ = cell.epoch;
    rebuild(remap);
  }
  evaluate_forces(s_.dt);
  kick(p_, half, flow_.gradient, x0);
}

Sample Simulation::measure() const {
  Sample m;
  m.step = step_;
  m.strain = strain();
  m.time = time();
  m.stress = measure_stress(box_, flow_, p_, nl_.pairs(), buffers_, s_.interactions.eta_f);
  m.flow = flow_observables(s_.flow, symmetric_part(m.stress.total()), flow_.strain_rate, s_.rate,
                            s_.interactions.eta_f);
  m.contacts = measure_contacts(box_, p_, nl_.pairs(), history_);
  m.scalar_fabric = scalar_component(s_.flow, m.contacts.fabric, flow_.strain_rate);
  m.lattice = box_.lattice();
  return m;
}

SimulationSnapshot Simulation::snapshot() const {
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
  return s;
}

}  // namespace rheodem
