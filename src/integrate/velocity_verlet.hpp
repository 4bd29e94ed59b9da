// Velocity-Verlet for translation and rotation, split in its three stages so the
// simulation loop can put the force evaluation between them:
//   kick(dt/2) -> drift(dt) -> forces(x(t+dt), U(t+dt/2)) -> kick(dt/2).
// Velocity-dependent forces (lubrication, drag) see the half-step velocities, as in
// LAMMPS's fix nve/sphere; for a damping c on a mass m this is stable for dt < 2 m/c.
//
// Equations of motion (SLLOD, Evans & Morriss), for the velocity relative to the imposed
// flow u = U - Gamma y, y = x - x0 (x0 the stagnation point):
//   m du/dt = F - m Gamma u,   dy/dt = Gamma y + u.
// In lab-frame velocities this is m dU/dt = F + m Gamma^2 y. For simple shear Gamma^2 = 0:
// it is Newton's law. For extension the extra term is what makes every periodic image of
// a particle obey the same equation (in lab-frame Newton an image displaced by H n would
// need an extra acceleration Gamma^2 H n); the two differ by terms of order St.
// The affine part of the drift is exact, y -> exp(Gamma dt) y, as is the cell's, so with
// pair forces off the affine flow (u = 0) is followed exactly through every crossing.
// Particles store lab-frame U; u is formed on the fly.
#pragma once

#include "core/sparse_mat3.hpp"
#include "state/particles.hpp"

namespace rheodem {

namespace detail {
template <class M>
void kick(Particles& p, double dt, const M& gamma, const Vec3& x0) {
  const int n = int(p.size());
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    const Vec3 affine = gamma * (p.position[i] - x0);
    Vec3 u = p.velocity[i] - affine;
    u += (dt / p.mass[i]) * p.force[i] - dt * (gamma * u);
    p.velocity[i] = u + affine;
    p.angular_velocity[i] += (dt / p.inertia[i]) * p.torque[i];
  }
}

template <class M>
void drift(Particles& p, double dt, const M& gamma_from, const M& gamma_to, const M& step, const Vec3& x0) {
  const int n = int(p.size());
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    const Vec3 y = p.position[i] - x0;
    const Vec3 u = p.velocity[i] - gamma_from * y;
    const Vec3 y1 = step * y + dt * u;
    p.position[i] = y1 + x0;
    p.velocity[i] = u + gamma_to * y1;
  }
}
}  // namespace detail

// u += dt (F/m - Gamma u), with u = U - Gamma (x - x0);  W += dt T/I.
inline void kick(Particles& p, double dt, const Mat3& gamma, const Vec3& x0) {
  if (is_diagonal_plus_xy(gamma)) detail::kick(p, dt, DiagonalPlusXY(gamma), x0);
  else detail::kick(p, dt, gamma, x0);
}

// y -> step y + dt u (step = exp(integral of Gamma over the step)), u kept:
// U = u + Gamma y at the new position, with the gradient at the step's start (u = U -
// gamma_from y) and end (U = u + gamma_to y1); the two differ in an oscillatory flow.
inline void drift(Particles& p, double dt, const Mat3& gamma_from, const Mat3& gamma_to, const Mat3& step,
                  const Vec3& x0) {
  if (is_diagonal_plus_xy(gamma_from) && is_diagonal_plus_xy(gamma_to) && is_diagonal_plus_xy(step))
    detail::drift(p, dt, DiagonalPlusXY(gamma_from), DiagonalPlusXY(gamma_to), DiagonalPlusXY(step), x0);
  else
    detail::drift(p, dt, gamma_from, gamma_to, step, x0);
}

// A steady flow: step = exp(Gamma dt).
inline void drift(Particles& p, double dt, const Mat3& gamma, const Mat3& step, const Vec3& x0) {
  drift(p, dt, gamma, gamma, step, x0);
}

// Without an imposed flow (Gamma = 0) the stages reduce to plain velocity-Verlet.
inline void kick(Particles& p, double dt) { kick(p, dt, Mat3::zero(), {}); }
inline void drift(Particles& p, double dt) { drift(p, dt, Mat3::zero(), Mat3::identity(), {}); }

}  // namespace rheodem
