// Velocity-Verlet (integrate/velocity_verlet.hpp) on a Simulation's state: half-kick, drift
// with the exact affine map, forces, half-kick. In a steady flow a step may leave its last
// half-kick to the next step's single pass (Simulation::step's defer_last_kick).
#pragma once

#include "sim/step_integrator.hpp"

namespace rheodem {

class VerletStep final : public StepIntegrator {
 public:
  void initial_forces(Simulation& sim) override;
  void step(Simulation& sim, bool defer_last_kick) override;
  void finish_step(Simulation& sim) override;
  bool step_unfinished() const override { return kick_pending_; }

 private:
  bool kick_pending_ = false;  // the last step's second half-kick is still to be done
};

}  // namespace rheodem
