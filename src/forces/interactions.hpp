// The pair loop: evaluates the pair laws (lubrication, contact) on every listed
// pair into per-pair buffers, then sums them per particle together with the
// Stokes drag. Each pair is evaluated once (Newton's third law: particle j gets
// -F); the per-particle sums run in a fixed order (own pairs, then pairs where the
// particle is second), so forces do not depend on the thread count at all.
#pragma once

#include <cstdint>
#include <vector>

#include "box/box.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/contact.hpp"
#include "forces/lubrication.hpp"
#include "neighbours/pair_list.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {

struct InteractionSettings {
  bool lubrication = true;
  bool contacts = true;
  double eta_f = 0.0;
  LubricationParams lub;
  ContactParams contact;
};

// Forces of the last evaluation, per listed pair (force on the first particle).
struct PairBuffers {
  std::vector<Vec3> lubrication_force;
  std::vector<Vec3> contact_force;
  std::vector<Vec3> torque1;
  std::vector<Vec3> torque2;

  void resize(int pairs);
};

struct ForceReport {
  double max_overlap = 0.0;  // largest overlap / smaller radius of its pair
  bool finite = true;        // every force and torque is a finite number
  int first_bad = -1;        // a particle with a non-finite force, if any
};

// Relative position and velocity of a listed pair at the current state.
PairKinematics pair_kinematics(const Box& box, const ImposedFlow& flow, const Particles& p,
                               const PairList& list, int i, int pair);

// Updates p.force and p.torque (and, for contacts, the springs in `history`,
// advanced over `dt`).
ForceReport compute_forces(const Box& box, const ImposedFlow& flow, const PairList& list,
                           const InteractionSettings& s, double dt, Particles& p,
                           ContactHistory& history, PairBuffers& buffers);

// The overlapping pair with the largest overlap ratio (for error messages); -1 if none.
int largest_overlap_pair(const Box& box, const Particles& p, const PairList& list);

}  // namespace rheodem
