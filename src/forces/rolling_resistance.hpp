// Rolling resistance (optional; not in the paper's model, off by default): a rolling
// spring with a Coulomb-like limit, the spring-dashpot-slider model of LAMMPS's granular
// `rolling sds` without its dashpot. A touching pair (overlap delta, n from 2 to 1, radii
// a1, a2, R = a1 a2 / (a1 + a2)) rolls at
//   v_r = R (W1 - W2) x n,
// and carries a rolling displacement xi: each step xi is rotated back into the tangent
// plane of the current n (keeping its length), grows by dt v_r, and is capped at
// k_r |xi| <= mu_r k_n delta (the contact then rolls freely at the limit). Its force
// F_r = -k_r xi acts at the contact only as a couple, with no net force:
//   G1 = R n x F_r,   G2 = -G1,
// so it resists relative rolling and does no work in rigid co-rotation (W1 = W2). It has no
// part in the stress (a pure couple's stresslet is zero); it acts through the rotations it
// changes. xi is the same seen from either particle ((W2 - W1) x (-n) = (W1 - W2) x n), so
// a re-sort that swaps a pair keeps it as it is. It is forgotten when the contact opens.
// The inertialess step takes it implicitly over a step h as a rotational resistance: the
// resistance scalars YC11 = YC22 = h k_r R^2, YC12 = -h k_r R^2 (rolling_resistance_scalars),
// dropped where the spring is at its limit.
#pragma once

#include "forces/contact.hpp"
#include "forces/lubrication.hpp"
#include "forces/pair_kinematics.hpp"

namespace rheodem {

// Its parameters are the contact's (ContactParams: k_r, mu_r, with k_n for the limit).

inline double rolling_radius(double a1, double a2) { return a1 * a2 / (a1 + a2); }

// The relative rolling velocity of the pair.
inline Vec3 rolling_velocity(const Vec3& W1, const Vec3& W2, const Vec3& n, double R) {
  return R * cross(W1 - W2, n);
}

// The rolling spring at the limit of a contact of overlap delta (to rounding, as the law caps it).
inline bool rolling_at_limit(const Vec3& xi, double delta, const ContactParams& p) {
  return p.k_r * norm(xi) >= (1.0 - 1e-9) * p.mu_r * p.k_n * delta;
}

// The spring rotated into the tangent plane of n, grown by dt v_r and capped.
inline Vec3 rolling_spring(const Vec3& xi, const Vec3& n, const Vec3& v_r, double delta, double dt,
                           const ContactParams& p) {
  const Vec3 u = project_spring(xi, n) + dt * (v_r - dot(v_r, n) * n);
  const double limit = p.mu_r * p.k_n * delta, u2 = norm2(u);
  if (p.k_r * p.k_r * u2 > limit * limit) return (limit / (p.k_r * std::sqrt(u2))) * u;
  return u;
}

// The couple of a rolling spring xi: torques on 1 and 2 (no force).
inline PairForce rolling_couple(const Vec3& xi, const Vec3& n, double R, const ContactParams& p) {
  PairForce f;
  f.torque1 = R * cross(n, -p.k_r * xi);
  f.torque2 = -1.0 * f.torque1;
  return f;
}

// One step of the law on a touching pair (normal n, overlap delta; k.r unused): its spring
// xi advanced over dt at the pair's velocities, and the couple of the new spring.
inline PairForce rolling_resistance_step(Vec3& xi, const PairKinematics& k, const Vec3& n, double delta, double dt,
                                         const ContactParams& p) {
  const double R = rolling_radius(k.a1, k.a2);
  xi = rolling_spring(xi, n, rolling_velocity(k.W1, k.W2, n, R), delta, dt, p);
  return rolling_couple(xi, n, R, p);
}

// Its resistance over a step h (see above): rotational scalars only; none where the spring
// xi of a contact of overlap delta is at its limit (it then grows no further).
inline LubricationScalars rolling_resistance_scalars(double a1, double a2, double delta, const Vec3& xi, double h,
                                                     const ContactParams& p) {
  if (!p.rolls() || rolling_at_limit(xi, delta, p)) return {};
  const double R = rolling_radius(a1, a2), c = h * p.k_r * R * R;
  LubricationScalars s;
  s.yc11 = c;
  s.yc22 = c;
  s.yc12 = -c;
  return s;
}

}  // namespace rheodem
