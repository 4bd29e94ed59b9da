#include "sim/verlet_step.hpp"

#include "box/matrix_exponential.hpp"
#include "integrate/velocity_verlet.hpp"
#include "sim/simulation.hpp"

namespace rheodem {

void VerletStep::initial_forces(Simulation& sim) { sim.evaluate_forces(0.0); }

void VerletStep::finish_step(Simulation& sim) {
  if (!kick_pending_) return;
  kick(sim.p_, 0.5 * sim.s_.dt, sim.flow_.gradient, sim.flow_.stagnation_point);
  kick_pending_ = false;
}

void VerletStep::step(Simulation& sim, bool defer_last_kick) {
  const Segment& seg = sim.protocol_[sim.seg_];
  const double half = 0.5 * sim.s_.dt;
  const Vec3& x0 = sim.flow_.stagnation_point;
  if (kick_pending_) {
    // The last step's half-kick, this step's and its drift in one pass (a deferred kick
    // implies a steady flow, and a new segment has finished it first).
    kick_kick_drift(sim.p_, half, sim.s_.dt, sim.flow_.gradient, sim.affine_step_, x0);
    kick_pending_ = false;
    ++sim.step_;
  } else if (!seg.oscillatory) {
    kick(sim.p_, half, sim.flow_.gradient, x0);
    drift(sim.p_, sim.s_.dt, sim.flow_.gradient, sim.affine_step_, x0);
    ++sim.step_;
  } else {
    kick(sim.p_, half, sim.flow_.gradient, x0);
    // The gradient changes within the step: the affine part follows the exact cell
    // strain increment, and U is re-formed with the gradient at the step's end.
    const double t0 = sim.segment_time(sim.step_), t1 = sim.segment_time(sim.step_ + 1);
    const ImposedFlow next = sim.flow_at(t1);
    const Mat3 affine = matrix_exponential((seg.cell_strain(t1) - seg.cell_strain(t0)) * seg.gradient);
    drift(sim.p_, sim.s_.dt, sim.flow_.gradient, next.gradient, affine, x0);
    ++sim.step_;
    sim.flow_ = next;
  }
  sim.enter_cell(seg.cell_strain(sim.segment_time(sim.step_)));
  sim.evaluate_forces(sim.s_.dt);
  if (defer_last_kick && !seg.oscillatory) kick_pending_ = true;
  else kick(sim.p_, half, sim.flow_.gradient, x0);
}

}  // namespace rheodem
