// Leading-order two-sphere lubrication resistances (Kim & Karrila; paper
// appendix A), for sphere 1 of radius a1 next to sphere 2 of radius a2,
// beta = a2/a1, at the dimensionless gap xi = 2h/(a1 + a2) (already regularised).
//
// Signs follow Kim & Karrila: YB11 and YB21 are negative. YC12 uses beta^2 (Jeffrey
// & Onishi's Y^C_12); the paper prints beta, which is correct only at beta = 1 and
// breaks the torque-free rigid rotation of unequal pairs (see MODEL.md).
#pragma once

#include <cmath>

#include "core/constants.hpp"

namespace rheodem {

struct Resistances {
  double XA11 = 0.0;  // squeeze, along n            [6 pi a1 ...]
  double YA11 = 0.0;  // shear, normal to n          [6 pi a1 ...]
  double YB11 = 0.0;  // translation-rotation, self  [-4 pi a1^2 ...]
  double YB21 = 0.0;  // translation-rotation, other [-4 pi a2^2 ...]
  double YC11 = 0.0;  // rotation, self              [8 pi a1^3 ...]
  double YC12 = 0.0;  // rotation, other             [8 pi a1^3 ...]
};

// YC11 alone (sphere 2's view of a pair needs only this one).
inline double yc11_resistance(double a1, double a2, double log_inv_xi) {
  const double b = a2 / a1;
  const double opb = 1.0 + b;
  return 8.0 * kPi * a1 * a1 * a1 * (2.0 * b / (5.0 * opb) * log_inv_xi);
}

// ln(1/xi) is passed in so a pair evaluated from both sides computes it once.
inline Resistances lubrication_resistances(double a1, double a2, double xi, double log_inv_xi) {
  const double b = a2 / a1;
  const double bp = 1.0 / b;
  const double opb = 1.0 + b;
  const double opb2 = opb * opb;
  const double opb3 = opb2 * opb;
  const double L = log_inv_xi;
  Resistances r;
  r.XA11 = 6.0 * kPi * a1 * (2.0 * b * b / opb3 / xi + b * (1.0 + 7.0 * b + b * b) / (5.0 * opb3) * L);
  r.YA11 = 6.0 * kPi * a1 * (4.0 * b * (2.0 + b + 2.0 * b * b) / (15.0 * opb3) * L);
  r.YB11 = -4.0 * kPi * a1 * a1 * (b * (4.0 + b) / (5.0 * opb2) * L);
  r.YB21 = -4.0 * kPi * a2 * a2 * (bp * (4.0 + bp) / (5.0 * (1.0 + bp) * (1.0 + bp)) * L);
  r.YC11 = yc11_resistance(a1, a2, L);
  r.YC12 = 8.0 * kPi * a1 * a1 * a1 * (b * b / (10.0 * opb) * L);
  return r;
}

inline Resistances lubrication_resistances(double a1, double a2, double xi) {
  return lubrication_resistances(a1, a2, xi, std::log(1.0 / xi));
}

}  // namespace rheodem
