// The velocities of the inertialess force balance at one state (resistance_matrix.hpp):
//   R (V - V_inf) = F_E + F_c,
// F_c the non-hydrodynamic forces and torques on each particle (contacts), with contact
// springs optionally taken implicitly over the coming step.
#pragma once

#include "box/box.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/lubrication.hpp"
#include "neighbours/pair_list.hpp"
#include "overdamped/resistance_matrix.hpp"
#include "overdamped/sparse_solver.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {

// On entry p.force and p.torque hold F_c and p.velocity, p.angular_velocity a guess (an
// iterative solver starts from it relative to the flow); on return they hold the solution.
SolveReport solve_force_balance(const Box& box, const ImposedFlow& flow, const PairList& list,
                                bool lubrication, const LubricationParams& lub,
                                const ImplicitContacts& contacts, Particles& p, ResistanceSolver& solver);

// Stress control (stress_control.hpp): the same balance at `flow` (rate g = flow.rate,
// gradient g G) and, in `unit_response`, the velocities relative to the flow per unit
// rate at this state: R u_1 = F_E(G), `unit_flow` the flow at g = 1 (solved from zero).
// One matrix, two right-hand sides.
SolveReport solve_force_balance_with_rate_response(const Box& box, const ImposedFlow& flow,
                                                   const ImposedFlow& unit_flow, const PairList& list,
                                                   bool lubrication, const LubricationParams& lub,
                                                   const ImplicitContacts& contacts, Particles& p,
                                                   ResistanceSolver& solver, Eigen::VectorXd& unit_response);

// Removes from p.force and p.torque what the contact forces grew by, to first order, over
// `dt` at the particles' velocities (the implicit contact law of contact_resistance.hpp).
// The midpoint scheme's corrector uses it to take the contact forces at its midpoint
// geometry back to the start of the step, from where backward Euler carries them to its
// end: stiff springs then relax as in the Euler scheme instead of lagging.
void subtract_contact_growth(const Box& box, const ImposedFlow& flow, const PairList& list,
                             const ContactHistory& history, double dt, const ContactParams& params,
                             Particles& p);

// Marks as sliding each touching pair whose spring is at the Coulomb limit (the
// inertialess step caps springs where they grow; this restores the flag the contact
// statistics read).
void mark_sliding_contacts(const Box& box, const Particles& p, const PairList& list,
                           const ContactParams& params, ContactHistory& history);

}  // namespace rheodem
