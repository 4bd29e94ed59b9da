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

#include "core/parallel.hpp"
#include "core/sparse_mat3.hpp"
#include "state/particles.hpp"

namespace rheodem {

namespace detail {
// One particle's kick and drift, written once for a vector type V with number type S:
// Vec3 and double, or four particles in SIMD lanes (core/vec3_lanes.hpp; the sparse
// shape's passes, velocity_verlet.cpp), which then give the same bits.
template <class V, class S, class M>
[[gnu::always_inline]] inline void kick_one(const V& x, V& U, const V& F, V& W, const V& T, const S& m, const S& I,
                                            double dt, const M& gamma, const V& x0) {
  const V affine = gamma * (x - x0);
  V u = U - affine;
  u = u + ((dt / m) * F - dt * (gamma * u));
  U = u + affine;
  W = W + (dt / I) * T;
}

template <class V, class M>
[[gnu::always_inline]] inline void drift_one(V& x, V& U, double dt, const M& gamma_from, const M& gamma_to,
                                             const M& step, const V& x0) {
  const V y = x - x0;
  const V u = U - gamma_from * y;
  const V y1 = step * y + dt * u;
  x = y1 + x0;
  U = u + gamma_to * y1;
}

// Particles [begin, end) one at a time.
template <class M>
void kick_range(Particles& p, int begin, int end, double dt, const M& gamma, const Vec3& x0) {
  parallel_for(begin, end, [&](int i) {
    kick_one(p.position[i], p.velocity[i], p.force[i], p.angular_velocity[i], p.torque[i], p.mass[i], p.inertia[i],
             dt, gamma, x0);
  });
}

template <class M>
void drift_range(Particles& p, int begin, int end, double dt, const M& gamma_from, const M& gamma_to, const M& step,
                 const Vec3& x0) {
  parallel_for(begin, end,
               [&](int i) { drift_one(p.position[i], p.velocity[i], dt, gamma_from, gamma_to, step, x0); });
}

// The last half-kick of a step, the first of the next (the same forces) and the next
// step's drift, particle by particle: bit for bit the three passes one after another.
template <class M>
void kick_kick_drift_range(Particles& p, int begin, int end, double half, double dt, const M& gamma, const M& step,
                           const Vec3& x0) {
  parallel_for(begin, end, [&](int i) {
    kick_one(p.position[i], p.velocity[i], p.force[i], p.angular_velocity[i], p.torque[i], p.mass[i], p.inertia[i],
             half, gamma, x0);
    kick_one(p.position[i], p.velocity[i], p.force[i], p.angular_velocity[i], p.torque[i], p.mass[i], p.inertia[i],
             half, gamma, x0);
    drift_one(p.position[i], p.velocity[i], dt, gamma, gamma, step, x0);
  });
}

template <class M>
void kick(Particles& p, double dt, const M& gamma, const Vec3& x0) {
  kick_range(p, 0, int(p.size()), dt, gamma, x0);
}

template <class M>
void drift(Particles& p, double dt, const M& gamma_from, const M& gamma_to, const M& step, const Vec3& x0) {
  drift_range(p, 0, int(p.size()), dt, gamma_from, gamma_to, step, x0);
}

// The sparse shape's passes, the particles four at a time in AVX lanes where the CPU has
// AVX2 (velocity_verlet.cpp) and the last n % 4 one at a time; false (nothing done) where
// it has not.
bool kick_in_lanes(Particles& p, double dt, const DiagonalPlusXY& gamma, const Vec3& x0);
bool drift_in_lanes(Particles& p, double dt, const DiagonalPlusXY& gamma_from, const DiagonalPlusXY& gamma_to,
                    const DiagonalPlusXY& step, const Vec3& x0);
bool kick_kick_drift_in_lanes(Particles& p, double half, double dt, const DiagonalPlusXY& gamma,
                              const DiagonalPlusXY& step, const Vec3& x0);
}  // namespace detail

// u += dt (F/m - Gamma u), with u = U - Gamma (x - x0);  W += dt T/I.
inline void kick(Particles& p, double dt, const Mat3& gamma, const Vec3& x0) {
  if (!is_diagonal_plus_xy(gamma)) return detail::kick(p, dt, gamma, x0);
  const DiagonalPlusXY g(gamma);
  if (!detail::kick_in_lanes(p, dt, g, x0)) detail::kick(p, dt, g, x0);
}

// y -> step y + dt u (step = exp(integral of Gamma over the step)), u kept:
// U = u + Gamma y at the new position, with the gradient at the step's start (u = U -
// gamma_from y) and end (U = u + gamma_to y1); the two differ in an oscillatory flow.
inline void drift(Particles& p, double dt, const Mat3& gamma_from, const Mat3& gamma_to, const Mat3& step,
                  const Vec3& x0) {
  if (!(is_diagonal_plus_xy(gamma_from) && is_diagonal_plus_xy(gamma_to) && is_diagonal_plus_xy(step)))
    return detail::drift(p, dt, gamma_from, gamma_to, step, x0);
  const DiagonalPlusXY from(gamma_from), to(gamma_to), by(step);
  if (!detail::drift_in_lanes(p, dt, from, to, by, x0)) detail::drift(p, dt, from, to, by, x0);
}

// A steady flow: step = exp(Gamma dt).
inline void drift(Particles& p, double dt, const Mat3& gamma, const Mat3& step, const Vec3& x0) {
  drift(p, dt, gamma, gamma, step, x0);
}

// kick(half) twice with the same forces (the end of one step and the start of the next),
// then drift(dt) in a steady flow, in one pass instead of three: the same bits, with each
// particle's data read and written once (the passes stream every particle array through
// the caches; with two threads the lines the pair loop shared between the cores move
// once, not three times).
inline void kick_kick_drift(Particles& p, double half, double dt, const Mat3& gamma, const Mat3& step,
                            const Vec3& x0) {
  if (!(is_diagonal_plus_xy(gamma) && is_diagonal_plus_xy(step)))
    return detail::kick_kick_drift_range(p, 0, int(p.size()), half, dt, gamma, step, x0);
  const DiagonalPlusXY g(gamma), by(step);
  if (!detail::kick_kick_drift_in_lanes(p, half, dt, g, by, x0))
    detail::kick_kick_drift_range(p, 0, int(p.size()), half, dt, g, by, x0);
}

// Without an imposed flow (Gamma = 0) the stages reduce to plain velocity-Verlet.
inline void kick(Particles& p, double dt) { kick(p, dt, Mat3::zero(), {}); }
inline void drift(Particles& p, double dt) { drift(p, dt, Mat3::zero(), Mat3::identity(), {}); }

}  // namespace rheodem
