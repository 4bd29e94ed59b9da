// Stress-controlled runs of the inertialess integrator (flow.control = "stress" or
// "pressure"): the rate is solved for at every step so that a prescribed stress holds.
//
// At a given state (positions, springs) everything the force balance gives is affine in
// the rate g of the imposed flow Gamma = g G (G per unit rate): with R (V - V_inf) =
// F_E + F_c (force_balance.hpp), F_E = g F_E(G) and F_c independent of g,
//   V - V_inf = g u_1 + u_0,   R u_1 = F_E(G),   R u_0 = F_c,
// and so is the stress the balance holds for,
//   sigma(g) = g sigma_1 + sigma_0,
//   sigma_1 = 2 eta_f E(G) + Einstein(E(G)) + S_pairs(G, V_inf(G) + u_1),
//   sigma_0 = sigma_c + S_pairs(0, u_0),
// S_pairs the stresslets -(1/V) sum F_1 r^T of the linear pair laws at those velocities
// (lubrication, and with implicit springs the contact forces' growth over the step) and
// sigma_c the contacts' stress at the step's start. A scalar of the stress, s(sigma) (the
// flow's viscosity-defining component, or the pressure -tr(sigma)/3), is then
// g s_1 + s_0, and the rate that gives the target s* exactly is
//   g = (s* - s_0) / s_1.
// With implicit springs the condition is on the stress with the contact forces at the
// step's end, the forces the balance holds for: the contact stress then follows the
// target at any step length. (Held on the start-of-step contact forces instead, the rate
// of a contact-dominated suspension would overshoot by dt / relaxation time each step.)
// With explicit springs sigma(g) is exactly the stress the run measures after the step
// (observables/stress.hpp), so the measured stress equals the target to rounding.
#pragma once

#include <optional>
#include <string>

#include "box/box.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/lubrication.hpp"
#include "neighbours/pair_list.hpp"
#include "observables/flow_observables.hpp"
#include "overdamped/resistance_matrix.hpp"
#include "state/particles.hpp"

namespace rheodem {

enum class FlowControl { rate, stress, pressure };

std::optional<FlowControl> flow_control(const std::string& name);
const char* flow_control_name(FlowControl c);

// The stress-controlled time step follows the solved rate: dt = strain_step / g, grown by at
// most this factor from one step to the next (the Euler scheme's velocities were solved
// with implicit springs over the previous step's length; a longer next step must stay
// close to it, and below twice it a stiff spring stays stable).
inline constexpr double kMaxStepGrowth = 1.25;

struct StressTarget {
  FlowControl control = FlowControl::rate;
  double value = 0.0;  // s*: the flow's scalar stress (stress) or the pressure
  FlowKind flow = FlowKind::shear;
  Mat3 unit_strain_rate;  // E(G), for a general flow's projection
};

// s(sigma): the flow's scalar component of the symmetric part of sigma (flow_observables.hpp)
// for stress control, -tr(sigma)/3 for pressure control.
double controlled_scalar(const StressTarget& t, const Mat3& sigma);

// -(1/V) sum over listed pairs of F_1 r^T, F_1 the force on the first particle of the linear
// pair law at the particles' velocities and the flow's image offsets: lubrication where it
// acts (if `lubrication`), plus what touching pairs enter into the matrix (their springs
// over contacts.dt and their dashpots, contact_resistance.hpp). The lubrication and dashpot
// parts are the same stresslets the pair loop's stress measures (observables/stress.hpp);
// the springs' part is the growth of the contact stress over contacts.dt.
Mat3 linear_pair_stress(const Box& box, const ImposedFlow& flow, const Particles& p, const PairList& list,
                        bool lubrication, const LubricationParams& lub, const ImplicitContacts& contacts);

// g = (s* - s_0) / s_1.
inline double controlled_rate(const StressTarget& t, double s0, double s1) { return (t.value - s0) / s1; }

}  // namespace rheodem
