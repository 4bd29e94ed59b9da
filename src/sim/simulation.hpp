// The time loop's state and one velocity-Verlet step. The simulation composes the
// deformation law, the neighbour list, the pair laws and the integrator; it owns the
// state and nothing else (output, checkpoints and progress live in the runner).
#pragma once

#include <limits>

#include <Eigen/Dense>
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
  bool step_unfinished() const { return kick_pending_; }
  Sample measure() const;
  // The stress by law (measure()) needs the lubrication force of each pair, which the pair
  // loop keeps only at the evaluations at or after this strain (by default, at every one:
  // -inf); measure() at a state whose evaluation did not keep them throws std::logic_error.
  // A run that measures at set strains keeps them only there: keeping them costs the
  // explicit step about 5 % (the inertialess one keeps them always).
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
  double controlled_value() const { return controlled_value_; }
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
  // The last force-balance solve (overdamped integrator).
  const SolveReport& last_solve() const { return last_solve_; }
  // Exact implicit springs: the force-balance residual (relative to |F_E| + |F_c|) of each
  // Newton iterate of the last step, the converged one last.
  const std::vector<double>& last_newton_residuals() const { return newton_residuals_; }
  // Exact implicit springs: the linear solves of the last step's Newton iterations, over
  // all its sub-steps, trial rates and attempts (0 otherwise).
  int last_newton_solves() const { return newton_solves_; }
  // Sub-steps the last overdamped step took (1: none; scheme.hpp).
  int last_substeps() const { return last_substeps_; }
  static constexpr int kMaxSubsteps = 1000;
  // Newton iterations (linear solves) an implicit step may take before it is halved.
  static constexpr int kMaxNewtonIterations = 25;
  // Halvings of a Newton step that does not lower the residual.
  static constexpr int kMaxLineSearchHalvings = 4;
  // Stress control with exact springs: secant iterations on the rate a step may take.
  static constexpr int kMaxRateIterations = 12;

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
  void step_verlet(bool defer_last_kick);
  void refuse_if_unfinished(const char* what) const;
  void step_overdamped();
  // Overdamped: contact forces at the current state, velocities solved for them, then
  // every force at those velocities (stress buffers; the total is the balance's residual).
  // `implicit_dt`: the step over which springs are taken implicitly.
  void settle(double implicit_dt);
  // The midpoint scheme's predictor: velocities at the half step (false: the half-step
  // state leaves the neighbour list's reach, the list must be rebuilt first).
  bool midpoint_velocities(double h, const Mat3& half_affine, ImposedFlow& half_flow, Particles& half,
                           ContactHistory& springs);
  // Overdamped: the state from segment time t0 to t1 (one step or a sub-step of it); false
  // (nothing moved) when the midpoint's half step would leave the neighbour list's reach.
  bool advance_overdamped(double t0, double t1);
  // The same with exact implicit springs (sim/implicit_step.cpp): the
  // velocities that balance the contact forces at the step's end, by Newton iterations;
  // false (nothing moved) when they do not converge or the step leaves the list's reach.
  bool advance_implicit(double t0, double t1);
  enum class NewtonOutcome { converged, left_list, not_converged };
  // Newton iterations for the step of length h from the current state, the hydrodynamics
  // at geometry (gbox, g); on convergence trial_ and trial_springs_ hold the step's end.
  // `next` is the flow at the step's end, `affine` the affine map over the step and M the
  // drift's factor on the velocities relative to gflow (the midpoint's half affine step).
  NewtonOutcome solve_implicit_step(const Box& gbox, const ImposedFlow& gflow, const Particles& g, double h,
                                    const ImposedFlow& next, const Mat3& affine, const Mat3& M);
  // One attempt at the step from segment time t0 to t1 (stress control: at `rate`).
  NewtonOutcome try_implicit_step(double t0, double t1, double rate);
  // Stress control: the rate (from `rate` on) whose step ends at the target; on convergence
  // `rate` holds it and trial_ the step's end.
  NewtonOutcome solve_controlled_step(double t0, double t1, double& rate);
  // The controlled scalar of the stress at the trial's end (what measure() gives after it).
  double trial_controlled_scalar();
  // The step's end from the current state with velocities u relative to gflow at g (springs
  // grown at g's geometry, positions carried by the exact affine map `affine` plus h M u,
  // springs capped at the Coulomb limit of the end's overlap): trial_, trial_springs_
  // (trial_grown_ before the cap) and trial_box_, with the contact forces there. False when
  // the end leaves the neighbour list's reach or a force is not finite.
  bool trial_step(const Box& gbox, const ImposedFlow& gflow, const Particles& g, const Eigen::VectorXd& u,
                  const Mat3& M, double h, const Mat3& affine, const ImposedFlow& next);
  // Sub-steps that `span` of time needs so that no particle moves more than
  // overdamped.max_displacement relative to the flow in one (from the current velocities).
  int substeps(double span) const;
  void check_force_report(const ForceReport& r);
  // The step over which the balance at the end of a step of length h takes springs implicitly.
  double implicit_dt(double h) const;
  // What touching pairs enter into the matrix: their springs taken implicitly over dt (none
  // when springs are explicit or dt = 0) and their dashpots; nothing with contacts off.
  // Sliding states from `h`.
  ImplicitContacts implicit_contacts(double dt, const ContactHistory* h) const;
  // Throws SimulationError when the last solve failed.
  void check_solve() const;
  void solve_velocities(const Box& box, const ImposedFlow& flow, Particles& p, const ContactHistory& h,
                        double implicit_dt);
  // Stress control: velocities and rate that balance the forces and hold the target, given
  // p.force (F_c) and `contact_stress`, the stress of those contact forces; `flow` becomes
  // the imposed flow at the solved rate.
  void solve_controlled(const Box& box, ImposedFlow& flow, Particles& p, const ContactHistory& h,
                        double implicit_dt, const Mat3& contact_stress);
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
  PairBuffers scratch_;  // overdamped: contact-only passes
  // Midpoint predictor's state and springs (kept so a step does not allocate them).
  Particles half_;
  ContactHistory half_springs_;
  // Implicit springs: a trial of the step (its end state, springs and cell) and the
  // velocities it was made with at the hydrodynamics' geometry.
  Particles trial_, trial_start_;
  ContactHistory trial_springs_, trial_grown_;
  std::vector<char> touching_;  // per listed pair: touching in the state a step starts from  // the trial's springs, capped and before the cap
  Box trial_box_;
  ImposedFlow trial_flow_;
  // Why the last advance returned false (for the error when sub-steps run out).
  bool newton_failed_ = false;
  std::unique_ptr<ResistanceSolver> solver_;
  SolveReport last_solve_;
  std::vector<double> newton_residuals_;
  int newton_solves_ = 0;
  int last_substeps_ = 1;
  bool kick_pending_ = false;  // the last step's second half-kick is still to be done
  double keep_stress_from_ = -std::numeric_limits<double>::infinity();  // keep_stress_parts_from
  // Stress control: the clock (time, strain), the last step's dt, the rate of the current
  // flow, the scalar held at the last solve, and the response state of its solve.
  double clock_time_ = 0.0;
  double clock_strain_ = 0.0;
  double last_dt_ = 0.0;
  double rate_ = 0.0;
  double controlled_value_ = 0.0;
  Particles response_;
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
