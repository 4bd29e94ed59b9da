// Time stepping of the inertialess integrator (run.integrator = "overdamped").
// The state of a step is (x, u, V): positions, tangential springs, and the velocities V
// that balance every force and torque at (x, u) (force_balance.hpp). One step of dt:
//   euler:    u += dt slip(V) (at x), x -> exp-affine drift of dt with V, then solve V at
//             the new (x, u).
//   midpoint: predictor half step x_h = drift(x, dt/2, V), u_h = u + dt/2 slip(V); solve
//             V_h at (x_h, u_h); then from (x, u) the full step with V_h: u += dt slip(V_h)
//             at the midpoint geometry, y -> exp(Gamma dt) y + dt exp(Gamma dt/2) u_h, u_h
//             = V_h - Gamma y_h the midpoint's velocity relative to the flow (the
//             exponential midpoint rule); solve V at the new state. Second order in dt.
// Stress: after each solve the explicit integrator's pair loop runs at the solved
// velocities (drag, lubrication and contact forces per pair: the same stresslets and
// observables). With explicit springs its total force on every particle is the balance's
// residual (tested zero to the solver's tolerance); with implicit springs the balance holds
// for the contact forces at the step's end, which differ from the state's by their growth
// over one step.
// Adaptive step: the run's steps keep one length dt (strain_step / rate: the largest strain
// per step, the grid of outputs and protocol segments; a stress-controlled run instead takes
// strain_step at the rate solved before each step, stress_control.hpp), and a step whose fastest particle
// would move more than max_displacement relative to the flow is taken in sub-steps: before
// each, the rest of the step is divided into n = ceil(max_i |V_i - V_inf(x_i)| rest /
// max_displacement) parts from the velocities then, and one part is taken; a midpoint
// half step that would leave the neighbour list's reach is retried shorter. Every choice
// follows from the state, so a restart repeats it exactly.
// The affine part of every drift is the exact exp(Gamma dt) of the explicit integrator,
// cells and remaps follow the same deformation laws, and springs are carried over list
// rebuilds in the same way, so every flow and boundary works with both integrators.
// Contact springs are explicit (their forces at the step's start) or implicit: backward
// Euler, their stiffness times the step entered into the matrix (contact_resistance.hpp).
// With implicit springs the midpoint scheme is second order in the hydrodynamics and
// backward Euler in the springs: its corrector solves at the midpoint geometry with the
// contact forces taken back to the step's start (less the predictor's growth) and the
// springs implicit over the whole step, and its predictor's velocities take them implicit
// over half a step. A stiff spring then relaxes by 1/(1 + dt k/zeta) per step, as in the
// Euler scheme; solved at the midpoint alone it would barely relax (1 - 4 zeta/(dt k)).
#pragma once

#include <cmath>
#include <optional>
#include <string>

#include "overdamped/sparse_solver.hpp"

namespace rheodem {

enum class Integrator { verlet, overdamped };

// The most sub-steps one step of the inertialess integrator may take.
inline constexpr int kMaxInertialessSubsteps = 1000;

// The sub-steps a span of `strain` needs at most `bound` strain each (bound 0: one); a
// span within rounding of a whole number of bounds takes that number.
inline double friction_substeps(double strain, double bound) {
  return bound > 0.0 ? std::ceil(strain / bound - 1e-9) : 1.0;
}
// The sub-steps a span is taken in after `halvings` failed sub-steps, where its bounds
// (the frictional strain bound, the displacement bound) ask for `bounded`: each failure
// halves the sub-step those bounds set.
inline int substeps_after_failures(int bounded, int halvings) { return bounded << halvings; }
enum class OverdampedScheme { euler, midpoint };

struct OverdampedSettings {
  OverdampedScheme scheme = OverdampedScheme::midpoint;
  SolverKind solver = SolverKind::pcg;
  double tolerance = 1e-6;
  bool implicit_springs = true;
  // Implicit springs with the contact forces at the step's end as the step makes them
  // (Newton iterations, sim/implicit_step.cpp) instead of their linear growth.
  bool exact_springs = false;
  // Largest displacement relative to the flow in one (sub-)step, absolute length; 0: off.
  double max_displacement = 0.0;
  // With friction and exact springs: the largest strain of one sub-step at the rate of the
  // flow then (0: no bound). Whole steps of 1e-3 strain follow velocity-Verlet as closely
  // (validation/exact_springs_results.md), but at the paper's stiffness their Newton
  // iterations fail on a developed contact network and each failure halves the sub-step:
  // sub-steps of 6.25e-5 converge without failing (bench/LOG.md, nineteenth round).
  double friction_strain_step = 0.0;
};

inline std::optional<Integrator> integrator_kind(const std::string& s) {
  if (s == "verlet") return Integrator::verlet;
  if (s == "overdamped") return Integrator::overdamped;
  return std::nullopt;
}

}  // namespace rheodem
