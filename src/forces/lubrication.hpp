// Short-range pairwise lubrication (paper eq. 1, with the sign corrections of
// MODEL.md). With n from 2 to 1 and dU = U2 - U1:
//   F1/eta_f = (XA11 nn + YA11 (I - nn)) dU + |YB11| (W1 x n) + |YB21| (W2 x n)
//   G1/eta_f = |YB11| dU x n - (I - nn)(YC11 W1 + YC12 W2)
//   G2/eta_f = |YB21| dU x n - (I - nn)(YC11' W2 + YC12 W1)   (sphere 2's view)
// and F2 = -F1. The Y^B terms enter with +|YB|: only then does a pair in rigid
// rotation feel no force (|YB11| + |YB21| = YA11 (a1 + a2)), a rotating sphere drag
// its neighbour along its surface, and the 12x12 resistance matrix stay symmetric.
// Acts for gaps h <= h_cut; below h_min the gap is replaced by h_min.
#pragma once

#include "core/natural_log.hpp"
#include "forces/pair_kinematics.hpp"
#include "forces/lubrication_coefficients.hpp"
#include "forces/resistances.hpp"

namespace rheodem {

struct LubricationParams {
  double eta_f = 0.0;
  double h_cut = 0.0;   // absolute length
  double h_min = 0.0;   // absolute length
};

inline bool lubrication_acts(double gap, const LubricationParams& p) { return gap <= p.h_cut; }

// The resistance scalars of a pair at a gap (h_min below h_min), all divided by eta_f:
// XA, YA, |YB11|, |YB21|, YC11, YC22, YC12. The force law below and the inertialess
// integrator's resistance matrix (overdamped/resistance_matrix.hpp) are built from them.
// A template over the number type S, so the pair loop can evaluate four pairs at once in
// SIMD lanes (S a vector of four doubles) with the very operations of the scalar law.
template <class S>
struct LubricationScalarsOf {
  S xa{}, ya{}, yb11{}, yb21{}, yc11{}, yc22{}, yc12{};
};
using LubricationScalars = LubricationScalarsOf<double>;

// The scalars of two resistances acting together on one pair (they add).
inline LubricationScalars operator+(const LubricationScalars& x, const LubricationScalars& y) {
  return {x.xa + y.xa,     x.ya + y.ya,     x.yb11 + y.yb11, x.yb21 + y.yb21,
          x.yc11 + y.yc11, x.yc22 + y.yc22, x.yc12 + y.yc12};
}

// In two parts, so the pair loop can compute xi where it has the gap: the dimensionless
// gap xi = max(gap, h_min) / mean radius, and the scalars from xi and L = ln(1/xi)
// (natural_log, core/natural_log.hpp: the same operations for one pair or four in lanes).
[[gnu::always_inline]] inline double lubrication_xi(double gap, const LubricationCoefficients& c,
                                                    const LubricationParams& p) {
  const double h = gap < p.h_min ? p.h_min : gap;
  return h * c.inv_mean_radius;
}

template <class S>
[[gnu::always_inline]] inline LubricationScalarsOf<S> lubrication_scalars_at(const S& xi, const S& L,
                                                                           const LubricationCoefficientsOf<S>& c) {
  return {c.xa_sq / xi + c.xa_log * L, c.ya * L, c.yb11 * L, c.yb21 * L, c.yc11 * L, c.yc22 * L, c.yc12 * L};
}

[[gnu::always_inline]] inline LubricationScalars lubrication_scalars(double gap, const LubricationCoefficients& c,
                                                                     const LubricationParams& p) {
  const double xi = lubrication_xi(gap, c, p);
  return lubrication_scalars_at(xi, -natural_log(xi), c);
}

// The linear pair law of a set of resistance scalars, times `factor` (eta_f for
// lubrication): the form every pair resistance here shares (contact springs and
// dashpots taken implicitly use it too, overdamped/contact_resistance.hpp). Written once
// for a vector type V of number type S: Vec3 and double, or four pairs in SIMD lanes
// (core/vec3_lanes.hpp), which then give the scalar law's results (to rounding where the
// lanes fuse multiply-adds).
template <class V, class S>
[[gnu::always_inline]] inline void resistance_law(const V& U1, const V& U2, const V& W1, const V& W2, const V& n,
                                                  const LubricationScalarsOf<S>& r, const S& factor, V& force1,
                                                  V& torque1, V& torque2) {
  const S xa = factor * r.xa, ya = factor * r.ya, yb11 = factor * r.yb11, yb21 = factor * r.yb21;
  const S yc11 = factor * r.yc11, yc22 = factor * r.yc22, yc12 = factor * r.yc12;
  const V dU = U2 - U1;
  // XA along n, YA across it: ya dU + (xa - ya) (dU . n) n; the two couplings to rotation
  // in one cross product, yb11 W1 x n + yb21 W2 x n = (yb11 W1 + yb21 W2) x n.
  force1 = ya * dU + ((xa - ya) * dot(dU, n)) * n + cross(yb11 * W1 + yb21 * W2, n);
  const V dUxn = cross(dU, n);
  const V c1 = yc11 * W1 + yc12 * W2;
  const V c2 = yc22 * W2 + yc12 * W1;
  torque1 = yb11 * dUxn - c1 + dot(c1, n) * n;  // - (I - nn) c1
  torque2 = yb21 * dUxn - c2 + dot(c2, n) * n;
}

[[gnu::always_inline]] inline PairForce pair_resistance_force(const PairKinematics& k, const Vec3& n,
                                                              const LubricationScalars& r, double factor) {
  PairForce out;
  resistance_law(k.U1, k.U2, k.W1, k.W2, n, r, factor, out.force1, out.torque1, out.torque2);
  return out;
}

// The pair law given the pair's unit normal n (from 2 to 1), its gap and the
// coefficients of its two radii (what the pair loop calls).
[[gnu::always_inline]] inline PairForce lubrication_force(const PairKinematics& k, const Vec3& n,
                                                          double gap,
                                                          const LubricationCoefficients& c,
                                                          const LubricationParams& p) {
  if (!lubrication_acts(gap, p)) return {};
  return pair_resistance_force(k, n, lubrication_scalars(gap, c, p), p.eta_f);
}

// The same law from the kinematics alone (geometry and coefficients computed here).
inline PairForce lubrication_force(const PairKinematics& k, const LubricationParams& p) {
  const double dist = norm(k.r);
  return lubrication_force(k, k.r / dist, dist - (k.a1 + k.a2), lubrication_coefficients(k.a1, k.a2),
                           p);
}

}  // namespace rheodem
