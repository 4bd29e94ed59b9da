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

#include "forces/pair_kinematics.hpp"
#include "forces/resistances.hpp"

namespace rheodem {

struct LubricationParams {
  double eta_f = 0.0;
  double h_cut = 0.0;   // absolute length
  double h_min = 0.0;   // absolute length
};

inline bool lubrication_acts(double gap, const LubricationParams& p) { return gap <= p.h_cut; }

inline PairForce lubrication_force(const PairKinematics& k, const LubricationParams& p) {
  PairForce out;
  const double dist = norm(k.r);
  const double gap = dist - (k.a1 + k.a2);
  if (!lubrication_acts(gap, p)) return out;
  const double h = gap < p.h_min ? p.h_min : gap;
  const double xi = 2.0 * h / (k.a1 + k.a2);
  const double L = std::log(1.0 / xi);
  const Resistances r1 = lubrication_resistances(k.a1, k.a2, xi, L);
  const double yc11_2 = yc11_resistance(k.a2, k.a1, L);  // YC11 seen from sphere 2
  const Vec3 n = k.r / dist;
  const Vec3 dU = k.U2 - k.U1;
  const double dUn = dot(dU, n);
  const Vec3 dU_normal = dUn * n;
  const Vec3 dU_tangential = dU - dU_normal;
  const double yb11 = -r1.YB11;  // |YB11|
  const double yb21 = -r1.YB21;  // |YB21|
  auto tangential = [&](const Vec3& v) { return v - dot(v, n) * n; };

  out.force1 = p.eta_f * (r1.XA11 * dU_normal + r1.YA11 * dU_tangential + yb11 * cross(k.W1, n) +
                          yb21 * cross(k.W2, n));
  const Vec3 dUxn = cross(dU, n);
  out.torque1 = p.eta_f * (yb11 * dUxn - tangential(r1.YC11 * k.W1 + r1.YC12 * k.W2));
  out.torque2 = p.eta_f * (yb21 * dUxn - tangential(yc11_2 * k.W2 + r1.YC12 * k.W1));
  return out;
}

}  // namespace rheodem
