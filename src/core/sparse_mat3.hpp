// The shape of matrix the imposed flows give, for passes that apply one matrix to every
// particle. Extension gives a diagonal gradient, simple shear a single entry (0, 1) and a
// cell step exp(Gamma dt) = I + Gamma dt: all are "diagonal plus (0, 1)", whose product
// with a vector takes five operations instead of the full product's fifteen (which were
// a third of the integrator's cost). Any other matrix is applied in full.
// The result equals the full product's: the skipped terms are zeros (only the sign of a
// zero result can differ).
#pragma once

#include "core/vec3.hpp"

namespace rheodem {

struct DiagonalPlusXY {
  double xx, yy, zz, xy;
  explicit DiagonalPlusXY(const Mat3& m) : xx(m(0, 0)), yy(m(1, 1)), zz(m(2, 2)), xy(m(0, 1)) {}
  // For a Vec3, or four in SIMD lanes (core/vec3_lanes.hpp).
  template <class V>
  V operator*(const V& v) const {
    return {xx * v.x + xy * v.y, yy * v.y, zz * v.z};
  }
};

// True when every entry of m off the diagonal but (0, 1) is zero.
inline bool is_diagonal_plus_xy(const Mat3& m) {
  return m(0, 2) == 0.0 && m(1, 0) == 0.0 && m(1, 2) == 0.0 && m(2, 0) == 0.0 && m(2, 1) == 0.0;
}

}  // namespace rheodem
