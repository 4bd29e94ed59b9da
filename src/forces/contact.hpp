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
};

struct ContactResult {
  PairForce force;
  Vec3 spring;          // updated tangential spring u
  bool sliding = false; // the Coulomb cap was applied
};

inline double contact_overlap(const PairKinematics& k) { return (k.a1 + k.a2) - norm(k.r); }

// Slip velocity of the contact point of 1 relative to that of 2.
inline Vec3 contact_slip_velocity(const PairKinematics& k, const Vec3& n) {
  return k.U1 - k.U2 - cross(k.a1 * k.W1 + k.a2 * k.W2, n);
}

// The spring is at the Coulomb limit of a contact of overlap delta (to rounding: the
// contact law caps it there exactly).
inline bool contact_at_coulomb_limit(const Vec3& spring, double delta, const ContactParams& p) {
  return p.k_t * norm(spring) >= (1.0 - 1e-9) * p.mu * p.k_n * delta;
}

// Rotates a spring into the plane normal to n, keeping its length.
inline Vec3 project_spring(const Vec3& u, const Vec3& n) {
  const double len2 = norm2(u);
  if (len2 == 0.0) return u;
  const Vec3 t = u - dot(u, n) * n;
  const double t2 = norm2(t);
  if (t2 == 0.0) return {};
  return std::sqrt(len2 / t2) * t;
}

// The law given the pair's unit normal n (from 2 to 1) and its overlap delta > 0
// (what the pair loop calls).
[[gnu::always_inline]] inline ContactResult contact_force(const PairKinematics& k, const Vec3& n,
                                                          double delta, const Vec3& spring,
                                                          double dt, const ContactParams& p) {
  ContactResult out;
  const Vec3 slip = contact_slip_velocity(k, n);
  Vec3 u = project_spring(spring, n) + dt * (slip - dot(slip, n) * n);
  const double limit = p.mu * p.k_n * delta;
  const double u2 = norm2(u);
  // Compared squared: the square root only for a contact that slides (then u2 > 0).
  if (p.k_t * p.k_t * u2 > limit * limit) {
    u = (limit / (p.k_t * std::sqrt(u2))) * u;
    out.sliding = true;
  }
  out.spring = u;
  out.force.force1 = p.k_n * delta * n - p.k_t * u;
  const Vec3 nxu = cross(n, u);
  out.force.torque1 = k.a1 * p.k_t * nxu;
  out.force.torque2 = k.a2 * p.k_t * nxu;
  if (p.gamma_n > 0.0 || p.gamma_t > 0.0) {
    const double vn = dot(slip, n);  // (U1 - U2) . n: rotation adds no normal slip
    const Vec3 st = slip - vn * n;
    const double gt = contact_at_coulomb_limit(u, delta, p) ? 0.0 : p.gamma_t;
    out.force.force1 -= p.gamma_n * vn * n + gt * st;
    const Vec3 nxs = cross(n, st);
    out.force.torque1 += (k.a1 * gt) * nxs;
    out.force.torque2 += (k.a2 * gt) * nxs;
  }
  return out;
}

// The same law from the kinematics alone. Precondition: contact_overlap(k) > 0.
inline ContactResult contact_force(const PairKinematics& k, const Vec3& spring, double dt,
                                   const ContactParams& p) {
  const double dist = norm(k.r);
  return contact_force(k, k.r / dist, (k.a1 + k.a2) - dist, spring, dt, p);
}

}  // namespace rheodem
