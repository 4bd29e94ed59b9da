// What a time integrator does to the state a Simulation holds (sim/simulation.hpp): the
// forces of a new or continued state, one step, and the completion of a step it left
// unfinished. Two implementations: velocity-Verlet (sim/verlet_step.hpp, the paper's
// method) and the inertialess force balance (sim/inertialess_step.hpp). Simulation keeps the
// state, the protocol and the neighbour list; an integrator keeps only its own workspace.
#pragma once

namespace rheodem {

class Simulation;

class StepIntegrator {
 public:
  virtual ~StepIntegrator() = default;
  // The forces (and, without inertia, the velocities) of the current state, springs not advanced.
  virtual void initial_forces(Simulation& sim) = 0;
  // One step of sim's current segment (segment changes are the simulation's).
  virtual void step(Simulation& sim, bool defer_last_kick) = 0;
  // Completes a step left unfinished (a deferred half-kick); nothing otherwise.
  virtual void finish_step(Simulation&) {}
  virtual bool step_unfinished() const { return false; }
};

}  // namespace rheodem
