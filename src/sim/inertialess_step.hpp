// The inertialess integrator (run.integrator = "overdamped", the St -> 0 limit of the model)
// on a Simulation's state: each step solves the force balance for the velocities
// (overdamped/), with the schemes of overdamped/scheme.hpp (Euler or midpoint), contact
// springs explicit, linearised implicit or exact (Newton iterations on the forces at the
// step's end), sub-steps that bound the displacement relative to the flow, and stress or
// pressure control (the rate solved for at each step). It keeps its solver and workspace;
// the state (particles, springs, cell, clock) is the simulation's.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "box/box.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/interactions.hpp"
#include "forces/pair_geometry.hpp"
#include "overdamped/contact_jacobian.hpp"
#include "overdamped/resistance_matrix.hpp"
#include "overdamped/scheme.hpp"
#include "overdamped/sparse_solver.hpp"
#include "sim/step_integrator.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {

struct SimulationSettings;

class InertialessStep final : public StepIntegrator {
 public:
  explicit InertialessStep(const SimulationSettings& s);

  void initial_forces(Simulation& sim) override;
  void step(Simulation& sim, bool defer_last_kick) override;

  // The last force-balance solve.
  const SolveReport& last_solve() const { return last_solve_; }
  // Exact implicit springs: the force-balance residual (relative to |F_E| + |F_c|) of each
  // Newton iterate of the last step, the converged one last.
  const std::vector<double>& last_newton_residuals() const { return newton_residuals_; }
  // Exact implicit springs: the linear solves of the last step's Newton iterations, over
  // all its sub-steps, trial rates and attempts (0 otherwise).
  int last_newton_solves() const { return newton_solves_; }
  // Sub-steps the last step took (1: none; scheme.hpp).
  int last_substeps() const { return last_substeps_; }
  // Stress control: the scalar the condition holds (stress_control.hpp) at the last solve,
  // from the contact forces the balance holds for (with implicit springs: at the step's end).
  double controlled_value() const { return controlled_value_; }

  static constexpr int kMaxSubsteps = kMaxInertialessSubsteps;
  // Newton iterations (linear solves) an implicit step may take before it is halved.
  static constexpr int kMaxNewtonIterations = 25;
  // Line-search points a Newton step that does not lower the residual may take.
  static constexpr int kMaxLineSearchCuts = 4;
  // Re-solves of a Newton correction with more sliding contacts moved to the sticking
  // branch (inertialess_step.cpp), at most.
  static constexpr int kMaxActiveSetPasses = 3;
  // A Newton solve whose residual has not halved over this many iterations (from the
  // 2 x this-th on) is given up for a shorter step.
  static constexpr int kStallWindow = 3;
  // Sub-steps in a row that must succeed before the next may grow (by 2).
  static constexpr int kGrowthStreak = 3;
  // Stress control with exact springs: secant iterations on the rate a step may take.
  static constexpr int kMaxRateIterations = 12;

 private:
  void step_overdamped();
  // Contact forces at the current state, velocities solved for them, then every force at
  // those velocities (stress buffers; the total is the balance's residual). `implicit_dt`:
  // the step over which springs are taken implicitly.
  void settle(double implicit_dt);
  // The midpoint scheme's predictor: velocities at the half step (false: the half-step
  // state leaves the neighbour list's reach, the list must be rebuilt first).
  bool midpoint_velocities(double h, const Mat3& half_affine, ImposedFlow& half_flow, Particles& half,
                           ContactHistory& springs);
  // The state from segment time t0 to t1 (one step or a sub-step of it); false (nothing
  // moved) when the midpoint's half step would leave the neighbour list's reach.
  bool advance_overdamped(double t0, double t1);
  // The same with exact implicit springs (sim/inertialess_step.cpp): the velocities that
  // balance the contact forces at the step's end, by Newton iterations; false (nothing
  // moved) when they do not converge or the step leaves the list's reach.
  bool advance_implicit(double t0, double t1);
  enum class NewtonOutcome { converged, left_list, not_converged };
  // Newton iterations for the step of length h from the current state, the hydrodynamics
  // at geometry (gbox, g); on convergence trial_ and trial_springs_ hold the step's end.
  // `next` is the flow at the step's end, `affine` the affine map over the step and M the
  // drift's factor on the velocities relative to gflow (the midpoint's half affine step).
  NewtonOutcome solve_implicit_step(const Box& gbox, const ImposedFlow& gflow, const Particles& g, double h,
                                    const ImposedFlow& next, const Mat3& affine, const Mat3& M);
  // A touching pair at the Coulomb limit in the trial (its spring grown in the step): its
  // geometry at the end, its normal at the growth geometry and its block in the Newton
  // matrix's nonsymmetric rest.
  struct SlidingPair {
    PairGeometry e;
    Vec3 n_g;
    std::size_t slot = 0;
  };
  // A sliding contact's linearisation holds only while its slip keeps its direction: the
  // tangential force mu k_n delta t does not resist more slip along t, so the correction
  // du may carry the slip back through zero, where the law sticks. Such contacts (the
  // correction's linearised spring reversed, or back inside the Coulomb limit) are
  // linearised on the sticking branch instead, k_t times the uncapped spring, with the
  // difference of that branch's force to the capped one on the right side, and du is
  // solved again with J, rest and misfit so changed (pblock: each listed pair's block), up
  // to kMaxActiveSetPasses times (a primal-dual active-set step). False when a re-solve
  // failed (last_solve_ holds it).
  bool stick_reversing_contacts(const std::vector<SlidingPair>& sliding, const std::vector<int>& pblock,
                                const BlockMatrix& J, const PairBlocks& rest, const Eigen::VectorXd& misfit,
                                double target, double h, const Mat3& M, Eigen::VectorXd& du, SolveReport& report);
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

  Simulation* sim_ = nullptr;  // the simulation of the call in progress
  PairBuffers scratch_;        // the non-hydrodynamic passes
  // Midpoint predictor's state and springs (kept so a step does not allocate them).
  Particles half_;
  ContactHistory half_springs_;
  // Exact springs: a trial of the step (its end state, springs and cell) and the velocities
  // it was made with at the hydrodynamics' geometry.
  Particles trial_, trial_start_;
  ContactHistory trial_springs_, trial_grown_;  // the trial's springs, capped and before the cap
  std::vector<char> touching_;  // per listed pair: touching in the state a step starts from
  Box trial_box_;
  ImposedFlow trial_flow_;
  // Why the last advance returned false (for the error when sub-steps run out).
  bool newton_failed_ = false;
  bool gmres_failed_ = false;  // and a GMRES solve of the last attempt stalled
  std::unique_ptr<ResistanceSolver> solver_;
  SolveReport last_solve_;
  std::vector<double> newton_residuals_;
  int newton_solves_ = 0;
  int last_substeps_ = 1;
  double controlled_value_ = 0.0;
  Particles response_;  // stress control: the response state of its solve
};

}  // namespace rheodem
