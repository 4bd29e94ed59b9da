// Dimensionless numbers and time scales that follow from a configuration, and the
// time step they allow (paper section 2; MODEL.md "Dynamics and parameters").
#pragma once

#include <string>
#include <vector>

#include "config/config.hpp"
#include "forces/pair_laws.hpp"

namespace rheodem {

struct DerivedNumbers {
  double stokes = 0.0;         // St = rho g a^2 / eta_f
  double rate_hat = 0.0;       // 2 g a / sqrt(k_n / (2 rho a))
  double contact_time = 0.0;   // pi sqrt(m_eff / k_n), smallest pair (two small spheres)
  double damping_time = 0.0;   // m_eff / (eta_f XA11(h_min)), same pair
  bool overdamped = false;     // run.integrator = "overdamped": no inertia, St and t_c play no part
  double viscous_rate = 0.0;   // eta_f a g / k_n (the overdamped model's stiffness number)
  double relaxation_time = 0.0;  // 6 pi eta_f a / k_n: a small sphere on a normal spring, Stokes drag alone
  // The stiffest central law (forces/pair_laws.hpp; the repulsion: F0 / lambda_D, at contact), k_R:
  double central_time = 0.0;             // pi sqrt(m_eff / k_R), as the contact time (inf: off)
  double central_relaxation_time = 0.0;  // 6 pi eta_f a / k_R (inf: off)
  double central_steps = 0.0;            // central_time / dt
  double linearised_overlap_error = 0.0;  // overdamped, implicit springs: (g dt)^2 / (3 pi eta_f a g / k_n)
  double dt = 0.0;             // the time step used
  double contact_steps = 0.0;  // contact_time / dt
  double damping_steps = 0.0;  // damping_time / dt
  long steps_per_strain = 0;   // 1 / (g dt), rounded
  std::vector<std::string> problems;  // reasons the run is refused
  std::vector<std::string> notes;     // what the run goes ahead with but its user should know
};

// The time step must resolve the contact time in at least this many steps and be no
// longer than the damping time (the explicit stability limit is 2 m_eff/c for one pair;
// a particle with several lubricated neighbours halves it).
inline constexpr double kMinContactSteps = 10.0;
inline constexpr double kMinDampingSteps = 1.0;
// The inertialess integrator with explicit contact springs is refused above this many
// relaxation times 6 pi eta_f a / k_n per step. Measured (bench/README.md, N = 200,
// phi = 0.55, mu = 1): the viscosity is unchanged from 0.1 to 10 of them and falls
// by a third at 20 and beyond, where the tangential springs oscillate into sliding
// (no overlap grows, so nothing else would stop such a run).
inline constexpr double kMaxExplicitRelaxationSteps = 5.0;
// The inertialess integrator with linearised implicit springs is refused where a loaded
// contact's overlap error over a step, about (g dt)^2 a (the exact affine drift and the
// pair's turning, which the linear law leaves out), exceeds this many times its equilibrium
// overlap 3 pi eta_f a^2 g / k_n: the ratio is (g dt)^2 / (3 pi eta_f a g / k_n), 106 at the
// paper's parameters and 1e-3 strain per step (tests/overdamped/test_implicit_step.cpp measures
// 105-2900 times the load there, and 0.07-1.1 at a ratio of 1).
inline constexpr double kMaxLinearisedOverlapError = 10.0;

// Frictionless inertialess runs (exact springs) near jamming: at phi >= kDenseStrainStepPhi
// a strain per step above kDenseStrainStep is noted. The stress's first-order error in the
// step grows towards jamming: from the same packings against velocity-Verlet (N = 1000, the
// paper's parameters; validation/strain_step_results.md) the default 1e-3 leaves it 0.6-0.7 %
// low at phi 0.57, 0.8 % at 0.58 (uniaxial extension) and 0.85-1.2 % at 0.60; 2.5e-4 0.2-0.5 %.
inline constexpr double kDenseStrainStepPhi = 0.575;
inline constexpr double kDenseStrainStep = 2.5e-4;

// The most time steps a run may take (a step count stays far inside a long).
inline constexpr double kMaxSteps = 1e13;

// Whether overdamped.friction_strain_step acts: contacts with friction and exact springs.
bool friction_sub_steps_act(const Config& c);

// The pair laws' settings of a configuration, in absolute units (forces/pair_laws.hpp).
InteractionSettings interaction_settings(const Config& c);

// The derived numbers; anything that makes the run impossible (a step count that would
// overflow, a step that is not finite, an output interval shorter than a step, or one
// of the limits above) is listed in `problems`.
DerivedNumbers derive(const Config& c);

// Human-readable summary of the derived numbers (printed at start).
std::string describe(const DerivedNumbers& d, const Config& c);

}  // namespace rheodem
