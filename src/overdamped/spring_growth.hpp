// The growth of the contacts' springs over an implicit step, for the contacts of the
// step's start that the step's kinematic geometry shows open.
//
// The exact implicit springs (sim/inertialess_step.cpp) grow each spring over the step h
// with the slip of the step's velocities at a geometry g: the step's start in the Euler
// scheme, the midpoint predicted from the state's velocities in the midpoint scheme. The
// pair loop that grows them (compute_forces) forgets the spring of a pair it sees open. The
// predictor moves particles in straight lines, which opens a turning pair by about
// |dx_t|^2 / 2r (dx_t its relative tangential displacement over half the step): at the
// paper's rate and a strain of 1e-3 per step ~1e-7 a, as much as a lightly loaded contact's
// overlap at the paper's stiffness. Such contacts touch at the step's start and end but
// would lose their tangential history at every step. They keep it: their springs, and the
// states of the laws with a history of their own, grow at g with g's normal like the
// others; the step's end decides, as for every contact, whether the pair still touches.
#pragma once

#include <vector>

#include "box/box.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/pair_laws.hpp"
#include "neighbours/pair_list.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {

// Whether contacts have springs to keep at all: friction, or a law with a history of its own.
bool keeps_springs(const InteractionSettings& s);

// For each listed pair q that touches at the step's start (start_touching[q]) and that the
// growth pass at g left open (grown.touching[q] == 0): its tangential spring and each
// history law's state taken from `start`, rotated into the tangent plane of g's normal and
// grown over h by the slip of g's velocities, by the contact law itself with `growth`'s
// parameters but no Coulomb limits (the step's end caps them, as the growth pass leaves
// every spring), and the pair marked touching and not sliding in `grown`. g holds the
// positions and the velocities of the step. Without friction and without a history law
// there is nothing to keep and nothing changes. Returns how many pairs it grew.
int grow_springs_of_pairs_open_at(const Box& box_g, const ImposedFlow& flow_g, const Particles& g, const PairList& list,
                                  const std::vector<char>& start_touching, const ContactHistory& start, double h,
                                  const InteractionSettings& growth, ContactHistory& grown);

}  // namespace rheodem
