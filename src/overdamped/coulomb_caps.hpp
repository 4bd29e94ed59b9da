// Coulomb's limit within a step of implicit springs (contact_resistance.hpp).
// The implicit law lets a sticking contact's tangential spring grow by dt times the slip
// over the step, linearly, with no limit: a contact whose spring the solved velocities
// carry past mu k_n delta is held by a tangential force the contact law will not give
// (the law caps the spring there after the step), so the balance was solved with more
// friction than the model has. Measured with bench/implicit_step_error.cpp (N = 200,
// phi = 0.5, k_n = 5e4, eta_f 0.5, a stress-controlled steady state, 1e-3 strain per step):
// at mu = 1 the contact stress of the persisting contacts after a step fell 4-7 % short of
// the one the balance was solved for (a quarter of the step: 1.5-2 %, about first order);
// with these caps 2-2.5 % (quarter step 0.5 %), the rest being the geometric terms of the
// normal overlap left explicit (contact_resistance.hpp); without friction 3.6 % (0.24 % at a
// quarter step: second order).
// The remedy is an active set: after a solve, every sticking contact whose predicted spring
// exceeds the limit is capped for this step (its tangential force fixed at the limit, in
// the predicted spring's direction, and taken out of the matrix), every capped one whose
// spring falls back below it released, and the balance solved again while the set changes
// (at most kMaxCoulombResolves times; the last solve's caps then stand, with their
// directions from the velocities before it).
#pragma once

#include <cstdint>
#include <vector>

#include "box/box.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/contact.hpp"
#include "neighbours/pair_list.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {

// Re-solves of the balance for the Coulomb limit at most, per solve.
inline constexpr int kMaxCoulombResolves = 4;

struct CoulombCaps {
  int changed = 0;     // contacts capped or released by this call (0: nothing was changed)
  Mat3 stress_change;  // -(1/V) sum dF_1 r^T of the changed tangential forces
};

// The spring u0 (in the tangent plane of n) grown over dt by the tangential part of `slip`,
// linearly as the implicit law has it; `limited`: the spring is past the Coulomb limit of
// overlap delta, and `spring` is the one at the limit in the grown spring's direction.
struct GrownSpring {
  Vec3 spring;
  bool limited = false;
};
GrownSpring grown_spring(const Vec3& u0, const Vec3& slip, const Vec3& n, double dt, double delta,
                         const ContactParams& params);

// For every touching listed pair not at the limit already (history's spring u, projected
// on the pair's tangent plane), the spring grown over dt by the particles' slip: capped
// (capped[q] = 1) when it passes the limit, released when a capped one does not. If any
// pair changed, every capped pair's tangential force and torques in p.force, p.torque
// (the state's contact forces plus the changes applied before, `applied` per pair: the
// spring's change) are set to those of its spring at the limit in the grown direction,
// released ones back to the state's; if none changed, nothing is touched.
CoulombCaps update_coulomb_caps(const Box& box, const ImposedFlow& flow, const PairList& list,
                                const ContactHistory& history, double dt, const ContactParams& params,
                                std::vector<std::uint8_t>& capped, std::vector<Vec3>& applied, Particles& p);

}  // namespace rheodem
