#include "box/deformation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "box/lattice_reduction.hpp"
#include "box/matrix_exponential.hpp"

namespace rheodem {

ShearDeformation::ShearDeformation(const Box& initial) : initial_(initial) {
  const Mat3& h = initial.lattice();
  if (h(1, 0) != 0.0 || h(2, 0) != 0.0 || h(2, 1) != 0.0)
    throw std::invalid_argument("shear deformation needs an upper-triangular cell");
}

double ShearDeformation::raw_tilt(double strain) const {
  const Mat3& h = initial_.lattice();
  return h(0, 1) + h(1, 1) * strain;
}

CellState ShearDeformation::cell_at(double strain) const {
  Mat3 h = initial_.lattice();
  const double lx = h(0, 0);
  const double k = std::floor(raw_tilt(strain) / lx + 0.5);
  h(0, 1) = raw_tilt(strain) - k * lx;
  CellState c{Box(h), {}};
  c.epoch.key[0] = std::int64_t(k);
  return c;
}

AffineDeformation::AffineDeformation(const Box& initial, const Mat3& gradient_per_rate)
    : initial_(initial), g_(gradient_per_rate) {}

CellState AffineDeformation::cell_at(double strain) const {
  return {Box(matrix_exponential(strain * g_) * initial_.lattice()), {}};
}

namespace {
double smallest_width(const Box& b) { return smallest_plane_width(b.lattice()); }
}  // namespace

double collapse_strain(const Deformation& d, double min_width, double max_strain) {
  if (smallest_width(d.box_at(0.0)) < min_width) return 0.0;
  // Scan in steps small enough to catch the first crossing, then bisect.
  const int samples = 2000;
  double lo = 0.0;
  for (int k = 1; k <= samples; ++k) {
    const double s = max_strain * double(k) / samples;
    if (smallest_width(d.box_at(s)) < min_width) {
      double hi = s;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (smallest_width(d.box_at(mid)) < min_width ? hi : lo) = mid;
      }
      return lo;
    }
    lo = s;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace rheodem
