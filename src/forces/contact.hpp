// Cundall-Strack frictional contact (paper eq. 3). For overlap
// delta = (a1 + a2) - abs(r) > 0 and n from 2 to 1:
//   F1 = k_n delta n - k_t u,   G1 = a1 k_t (n x u),   G2 = a2 k_t (n x u),
// u the tangential spring. Each step u is first rotated back into the tangent plane
// of the current n (keeping its length), then grows by dt times the tangential slip
// velocity U1 - U2 - (a1 W1 + a2 W2) x n, and is finally capped at the Coulomb
// limit abs(k_t u) <= mu k_n delta (the contact then slides). A contact that opens
// forgets its spring (the caller resets it).
//
// Optional dashpots (not in the paper's model; off by default) add, with v = U1 - U2 and
// s_t the tangential part of the slip velocity,
//   F1 += -gamma_n (v . n) n - gamma_t s_t,   G1 += a1 gamma_t (n x s_t),   G2 += a2 gamma_t (n x s_t),
// the tangential one only while the spring is inside the Coulomb cone (a sliding contact's
// tangential force stays mu k_n delta). Velocity-Verlet takes them explicitly; the
// inertialess integrator enters them into its resistance matrix
// (overdamped/contact_resistance.hpp), where they damp the contact's relaxation and so let
// explicit springs take longer steps.
#pragma once

#include "forces/pair_kinematics.hpp"

namespace rheodem {

struct ContactParams {
  double k_n = 0.0;
  double k_t = 0.0;
  double mu = 0.0;
  double gamma_n = 0.0;  // normal dashpot (force per unit normal relative velocity)
  double gamma_t = 0.0;  // tangential dashpot (force per unit slip velocity)
  // Rolling resistance (rolling_resistance.hpp; optional): rolling stiffness k_r and limit
  // mu_r; k_r = 0: none.
  double k_r = 0.0;
  double mu_r = 0.0;

  bool has_dashpots() const { return gamma_n > 0.0 || gamma_t > 0.0; }
  bool rolls() const { return k_r > 0.0; }
};

struct ContactResult {
  PairForce force;
  Vec3 spring;          // updated tangential spring u
  bool sliding = false; // the Coulomb cap was applied
};

inline double contact_overlap(const PairKinematics& k) { return (k.a1 + k.a2) - norm(k.r); }

// The spring is at the Coulomb limit of a contact of overlap delta (to rounding: the
// contact law caps it there exactly). The laws below are templates over the vector type
// V and number type S (Vec3 and double, or four contacts in SIMD lanes: the pair loop
// evaluates four at once with the very same operations, so with the same results, to
// rounding where the lanes fuse multiply-adds).
template <class V, class S>
[[gnu::always_inline]] inline auto contact_at_coulomb_limit(const V& spring, const S& delta, const ContactParams& p) {
  return p.k_t * square_root(norm2(spring)) >= (1.0 - 1e-9) * p.mu * p.k_n * delta;
}

// Rotates a spring into the plane normal to n, keeping its length.
template <class V>
[[gnu::always_inline]] inline V project_spring(const V& u, const V& n) {
  const auto len2 = norm2(u);
  const V t = u - dot(u, n) * n;
  const auto t2 = norm2(t);
  return select(len2 == 0.0, u, select(t2 == 0.0, V{}, square_root(len2 / t2) * t));
}

// The law given the pair's unit normal n (from 2 to 1) and its overlap delta > 0, for
// velocities U1, U2, W1, W2 and radii a1, a2: the new spring, the force on 1, the torques,
// and whether the Coulomb cap was applied (a bool, or a mask per lane). In three parts,
// which the pair loop's lanes take in two passes (the spring's update is a long chain of
// divisions and square roots: shorter loops let the processor overlap more of them).

// Slip velocity of the contact point of 1 relative to that of 2.
template <class V, class S>
[[gnu::always_inline]] inline V contact_slip(const V& U1, const V& U2, const V& W1, const V& W2, const S& a1,
                                             const S& a2, const V& n) {
  return U1 - U2 - cross(a1 * W1 + a2 * W2, n);
}

// The spring rotated into the tangent plane, grown by dt times the tangential slip and
// capped at the Coulomb limit.
template <class V, class S, class Mask>
[[gnu::always_inline]] inline V contact_spring(const V& slip, const V& n, const S& delta, const V& spring, double dt,
                                               const ContactParams& p, Mask& sliding) {
  const V u = project_spring(spring, n) + dt * (slip - dot(slip, n) * n);
  const S limit = p.mu * p.k_n * delta;
  const S u2 = norm2(u);
  // Compared squared: the square root only for a contact that slides (then u2 > 0).
  sliding = p.k_t * p.k_t * u2 > limit * limit;
  return select(sliding, (limit / (p.k_t * square_root(u2))) * u, u);
}

// The force and torques of the updated spring u (slip is read only with dashpots).
template <class V, class S>
[[gnu::always_inline]] inline void contact_forces(const V& slip, const V& n, const S& delta, const V& u, const S& a1,
                                                  const S& a2, const ContactParams& p, V& force1, V& torque1,
                                                  V& torque2) {
  force1 = p.k_n * delta * n - p.k_t * u;
  const V nxu = cross(n, u);
  torque1 = a1 * p.k_t * nxu;
  torque2 = a2 * p.k_t * nxu;
  if (p.has_dashpots()) {
    const S vn = dot(slip, n);  // (U1 - U2) . n: rotation adds no normal slip
    const V st = slip - vn * n;
    const S none{};
    const S gt = contact_at_coulomb_limit(u, delta, p) ? none : none + p.gamma_t;
    force1 = force1 - (p.gamma_n * vn * n + gt * st);
    const V nxs = cross(n, st);
    torque1 = torque1 + (a1 * gt) * nxs;
    torque2 = torque2 + (a2 * gt) * nxs;
  }
}

[[gnu::always_inline]] inline ContactResult contact_force(const PairKinematics& k, const Vec3& n,
                                                          double delta, const Vec3& spring,
                                                          double dt, const ContactParams& p) {
  ContactResult out;
  const Vec3 slip = contact_slip(k.U1, k.U2, k.W1, k.W2, k.a1, k.a2, n);
  out.spring = contact_spring(slip, n, delta, spring, dt, p, out.sliding);
  contact_forces(slip, n, delta, out.spring, k.a1, k.a2, p, out.force.force1, out.force.torque1, out.force.torque2);
  return out;
}

// The force on the first particle of a touching pair without dashpots, from its separation
// r (from 2 to 1) and its updated spring u: what contact_forces gave the pair loop, by the
// same operations on the same numbers (the pair loop's normal and overlap; the same bits
// as its scalar stages, to rounding its lanes, which fuse multiply-adds). For the stress
// by origin, which need not keep every contact's force.
inline Vec3 spring_contact_force(const Vec3& r, double a1, double a2, const Vec3& u, const ContactParams& p) {
  const double dist = std::sqrt(norm2(r));
  Vec3 force1, torque1, torque2;
  contact_forces(Vec3{}, r / dist, -(dist - (a1 + a2)), u, a1, a2, ContactParams{p.k_n, p.k_t, p.mu}, force1,
                 torque1, torque2);
  return force1;
}

// The same law from the kinematics alone. Precondition: contact_overlap(k) > 0.
inline ContactResult contact_force(const PairKinematics& k, const Vec3& spring, double dt,
                                   const ContactParams& p) {
  const double dist = norm(k.r);
  return contact_force(k, k.r / dist, (k.a1 + k.a2) - dist, spring, dt, p);
}

}  // namespace rheodem
