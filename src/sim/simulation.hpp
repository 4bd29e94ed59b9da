// The time loop's state and one velocity-Verlet step. The simulation composes the
// deformation law, the neighbour list, the pair laws and the integrator; it owns the
// state and nothing else (output, checkpoints and progress live in the runner).
#pragma once

#include <limits>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "box/boundaries.hpp"
#include "box/deformation.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/interactions.hpp"
#include "neighbours/pair_list.hpp"
#include "observables/contact_statistics.hpp"
#include "observables/flow_observables.hpp"
#include "observables/stress.hpp"
#include "overdamped/scheme.hpp"
#include "overdamped/sparse_solver.hpp"
#include "overdamped/stress_control.hpp"
#include "observables/sample.hpp"
#include "sim/protocol.hpp"
#include "sim/inertialess_step.hpp"
#include "sim/step_integrator.hpp"
#include "state/snapshot.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {

struct Config;

// A run stopped by a failure of the physics (NaN, excessive overlap, escape).
class SimulationError : public std::runtime_error {
 public:
  SimulationError(const std::string& what, long step) : std::runtime_error(what), step_(step) {}
  long step() const { return step_; }

 private:
  long step_;
};

struct SimulationSettings {
  FlowKind flow = FlowKind::shear;
  Boundaries boundaries = Boundaries::lees_edwards;
  double rate = 0.0;
  Mat3 gradient;              // velocity gradient per unit rate (Gamma = rate * gradient)
  Vec3 stagnation_point;      // of the imposed flow (the cell centre unless a test moves it)
  double dt = 0.0;
  double skin = 0.0;          // absolute length
  bool sort = true;           // spatial re-sort of the particles at each list rebuild
  double max_overlap = 0.1;   // fraction of the smaller radius
  InteractionSettings interactions;
  Integrator integrator = Integrator::verlet;
  OverdampedSettings overdamped;  // run.integrator = "overdamped"
  // flow.control = "stress" / "pressure" (overdamped only; overdamped/stress_control.hpp): the
  // rate is solved for each step, `rate` above only sets the first step's dt, and every step
  // takes dt = strain_step / (the rate then), grown by at most kMaxStepGrowth per step.
  StressTarget control;
  double strain_step = 0.0;
  double max_dt = std::numeric_limits<double>::infinity();  // explicit springs' bound on dt
  // The run's segments (sim/protocol.hpp); empty: one steady segment of the flow above
  // (flow, gradient, rate, boundaries) without end.
  std::vector<Segment> protocol;
};

SimulationSettings simulation_settings(const Config& c, double dt);


class Simulation {
  friend class VerletStep;
  friend class InertialessStep;

 public:
  // A new run: velocities are set to the imposed flow, forces evaluated once.
  Simulation(const SimulationSettings& s, Particles particles, const Box& initial_box);
  // A continued run from a snapshot.
  Simulation(const SimulationSettings& s, const SimulationSnapshot& snap);
  // A new run (strain 0) of a new flow from the final state of another run, keeping
  // every particle's non-affine velocity (U - Gamma_old x becomes U - Gamma_new x) and
  // every contact's tangential spring; the cell starts where the other run left it.
  static Simulation continue_in_new_flow(const SimulationSettings& s, const SimulationSnapshot& snap);

  // One time step of the configured integrator. With defer_last_kick, a velocity-Verlet
  // step in a steady flow leaves its last half-kick for the next step to do in one pass
  // with that step's first half-kick and drift (kick_kick_drift: the same bits, one pass
  // over the particles instead of three). Until finish_step() or the next step, the
  // velocities are then half a kick behind: particles(), measure() and snapshot() refuse
  // to run (std::logic_error), so a caller that forgets finish_step() before looking at
  // the state finds out. Without it (the default) a step is complete when it returns.
  void step(bool defer_last_kick = false);
  // Does a deferred half-kick, if any (otherwise nothing).
  void finish_step();
  bool step_unfinished() const { return integrator_->step_unfinished(); }
  Sample measure() const;
  // The stress by law (measure()) needs the lubrication force of each pair, which the pair
  // loop keeps only at the evaluations at or after this strain (by default, at every one:
  // -inf); measure() at a state whose evaluation did not keep them throws std::logic_error.
  // A run that measures at set strains keeps them only there: keeping them adds a store
  // per lubricated pair to the explicit step's pair loop (the inertialess one keeps them
  // always).
  void keep_stress_parts_from(double strain) { keep_stress_from_ = strain; }
  SimulationSnapshot snapshot() const;

  long steps() const { return step_; }
  double time() const { return controlled() ? clock_time_ : double(step_) * s_.dt; }
  // The run's strain coordinate: g dt per step, summed over the segments (stress control:
  // the solved rate times dt, summed).
  double strain() const;
  // The rate is solved for at each step (flow.control = "stress" or "pressure").
  bool controlled() const { return s_.control.control != FlowControl::rate; }
  // Stress control: the rate solved at this state (that of the flow now).
  double controlled_rate() const { return rate_; }
  // Stress control: the scalar the condition holds (stress_control.hpp) at the last solve,
  // from the contact forces the balance holds for (with implicit springs: at the step's end).
  double controlled_value() const { return inertialess().controlled_value(); }
  int segment() const { return seg_; }
  const std::vector<Segment>& protocol() const { return protocol_; }
  // First step of each segment and, last, the total (sim/protocol.hpp).
  const std::vector<long>& segment_begins() const { return begins_; }
  // The first step whose strain coordinate reaches `strain` (at most the protocol's end).
  long steps_to_strain(double strain) const;
  // The current segment's flow at its nominal rate (the peak rate of an oscillation).
  ImposedFlow nominal_flow() const;
  const Mat3& initial_lattice() const { return initial_lattice_; }
  const Box& box() const { return box_; }
  const Deformation& deformation() const { return *deformation_; }
  const Particles& particles() const {
    refuse_if_unfinished("particles");
    return p_;
  }
  const ImposedFlow& flow() const { return flow_; }
  const NeighbourList& neighbours() const { return nl_; }
  const ContactHistory& history() const { return history_; }
  const SimulationSettings& settings() const { return s_; }
  // Largest overlap seen at the last force evaluation (fraction of the smaller radius).
  double last_max_overlap() const { return last_overlap_; }
  long neighbour_builds() const { return nl_.builds() + nl_builds_offset_; }
  // The inertialess integrator's reports of the last step (sim/inertialess_step.hpp): its
  // solve, Newton residuals and solves, sub-steps (std::logic_error with velocity-Verlet).
  const InertialessStep& inertialess() const;
  const SolveReport& last_solve() const { return inertialess().last_solve(); }
  const std::vector<double>& last_newton_residuals() const { return inertialess().last_newton_residuals(); }
  int last_newton_solves() const { return inertialess().last_newton_solves(); }
  int last_substeps() const { return inertialess().last_substeps(); }

 private:
  Simulation(const SimulationSettings& s, const SimulationSnapshot& start, bool fresh_list);
  // `remap`: the cell's basis changed, so particles may lie a few cells out of the new one.
  void rebuild(bool remap = false);
  // A step's end: the cell of the deformation law at this cell strain, and a new neighbour
  // list if the basis changed (a remap) or the particles left the list's reach.
  void enter_cell(double cell_strain);
  void evaluate_forces(double spring_dt);
  // Forces (and, without inertia, velocities) of the current state, springs not advanced.
  void initial_forces();
  void refuse_if_unfinished(const char* what) const;
  void check_force_report(const ForceReport& r);
  // The steady flow of the (only) segment at a rate (stress control).
  ImposedFlow controlled_flow(double rate) const;
  // The argument of the segment's deformation law at the current step.
  double cell_strain_now() const;
  // Sets up the protocol (segments, their steps and starting cells).
  void init_protocol(const Mat3& initial_lattice);
  // Time since the current segment started after `step` steps.
  double segment_time(long step) const { return double(step - begins_[seg_]) * s_.dt; }
  ImposedFlow flow_at(double tau) const;
  ImposedFlow flow_with_rate(double rate) const;  // the segment's gradient at this rate
  // Deformation law and cell of segment `seg_` at the current step.
  void enter_segment_law();
  // The change to segment k at the start of a step (see protocol.hpp).
  void begin_segment(int k);

  SimulationSettings s_;
  ImposedFlow flow_;
  Mat3 affine_step_;  // exp(Gamma dt): the affine part of one drift
  std::unique_ptr<Deformation> deformation_;
  Box box_;
  CellEpoch epoch_;
  long step_ = 0;
  Particles p_;
  NeighbourList nl_;
  ContactHistory history_;
  PairBuffers buffers_;
  std::unique_ptr<StepIntegrator> integrator_;
  double keep_stress_from_ = -std::numeric_limits<double>::infinity();  // keep_stress_parts_from
  // Stress control: the clock (time, strain), the last step's dt and the rate of the current flow.
  double clock_time_ = 0.0;
  double clock_strain_ = 0.0;
  double last_dt_ = 0.0;
  double rate_ = 0.0;
  double last_overlap_ = 0.0;
  long nl_builds_offset_ = 0;
  Mat3 initial_lattice_;
  std::vector<Segment> protocol_;
  std::vector<long> begins_;
  std::vector<Mat3> segment_cells_;
  std::vector<double> segment_offsets_;  // strain coordinate at each segment's start
  int seg_ = 0;
};

}  // namespace rheodem
