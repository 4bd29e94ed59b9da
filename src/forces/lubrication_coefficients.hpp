// The lubrication resistances of resistances.hpp factored into what depends only on
// the two radii (computed once per pair of species) and what depends on the gap:
//   XA11 = xa_sq / xi + xa_log L,   YA11 = ya L,   |YB11| = yb11 L,   |YB21| = yb21 L,
//   YC11 = yc11 L,   YC11 (sphere 2's view) = yc22 L,   YC12 = yc12 L,
// with L = ln(1/xi). The pair loop then costs one log and no division by radii;
// lubrication_coefficients is tested against lubrication_resistances.
#pragma once

#include <cmath>
#include <vector>

#include "core/constants.hpp"

namespace rheodem {

// A template over the number type S like LubricationScalarsOf (lubrication.hpp): the pair
// loop gathers four pairs' coefficients into SIMD lanes. The eight law coefficients come
// first and in this order (the lanes' transposing load reads them in two groups of four).
template <class S>
struct LubricationCoefficientsOf {
  S xa_sq{}, xa_log{}, ya{}, yb11{};
  S yb21{}, yc11{}, yc22{}, yc12{};
  S inv_mean_radius{};  // 2 / (a1 + a2): xi = h * inv_mean_radius
};
using LubricationCoefficients = LubricationCoefficientsOf<double>;

inline LubricationCoefficients lubrication_coefficients(double a1, double a2) {
  const double b = a2 / a1;
  const double bp = 1.0 / b;
  const double opb = 1.0 + b;
  const double opb2 = opb * opb;
  const double opb3 = opb2 * opb;
  const double opbp = 1.0 + bp;
  LubricationCoefficients c;
  c.xa_sq = 6.0 * kPi * a1 * (2.0 * b * b / opb3);
  c.xa_log = 6.0 * kPi * a1 * (b * (1.0 + 7.0 * b + b * b) / (5.0 * opb3));
  c.ya = 6.0 * kPi * a1 * (4.0 * b * (2.0 + b + 2.0 * b * b) / (15.0 * opb3));
  c.yb11 = 4.0 * kPi * a1 * a1 * (b * (4.0 + b) / (5.0 * opb2));
  c.yb21 = 4.0 * kPi * a2 * a2 * (bp * (4.0 + bp) / (5.0 * opbp * opbp));
  c.yc11 = 8.0 * kPi * a1 * a1 * a1 * (2.0 * b / (5.0 * opb));
  c.yc22 = 8.0 * kPi * a2 * a2 * a2 * (2.0 * bp / (5.0 * opbp));
  c.yc12 = 8.0 * kPi * a1 * a1 * a1 * (b * b / (10.0 * opb));
  c.inv_mean_radius = 2.0 / (a1 + a2);
  return c;
}

// Coefficients for every pair of the distinct radii of a system, looked up by the
// particles' radius classes (class = index of the radius in `radii`).
class LubricationTable {
 public:
  LubricationTable() = default;
  explicit LubricationTable(const std::vector<double>& radii) : k_(int(radii.size())) {
    table_.resize(radii.size() * radii.size());
    for (int i = 0; i < k_; ++i)
      for (int j = 0; j < k_; ++j) table_[i * k_ + j] = lubrication_coefficients(radii[i], radii[j]);
  }
  // The table as a pointer and its size, for loops that keep them in registers.
  struct View {
    const LubricationCoefficients* data;
    int k;
    const LubricationCoefficients& operator()(int class1, int class2) const { return data[class1 * k + class2]; }
  };
  View view() const { return {table_.data(), k_}; }
  const LubricationCoefficients& operator()(int class1, int class2) const { return view()(class1, class2); }

 private:
  int k_ = 0;
  std::vector<LubricationCoefficients> table_;
};

}  // namespace rheodem
