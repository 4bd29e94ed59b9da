#include "box/kraynik_reinelt.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "box/lattice_reduction.hpp"

namespace rheodem {

namespace {

Vec3 diagonal_of(const Mat3& g) { return {g(0, 0), g(1, 1), g(2, 2)}; }

bool is_diagonal(const Mat3& g) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j && g(i, j) != 0.0) return false;
  return true;
}

// Rows of `h` given as vectors; the sign of the last flipped if needed for det > 0.
Mat3 rows_to_cell(const std::array<Vec3, 3>& rows) {
  Mat3 h;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) h(i, j) = rows[i][j];
  if (determinant(h) < 0.0)
    for (int j = 0; j < 3; ++j) h(2, j) = -h(2, j);
  return h;
}

}  // namespace

KraynikReineltLattice planar_kraynik_reinelt(int stretch_axis, int compress_axis) {
  if (stretch_axis == compress_axis || stretch_axis < 0 || stretch_axis > 2 || compress_axis < 0 ||
      compress_axis > 2)
    throw std::invalid_argument("planar Kraynik-Reinelt needs two different axes");
  const int neutral = 3 - stretch_axis - compress_axis;
  const double root5 = std::sqrt(5.0);
  const double lambda = 0.5 * (3.0 + root5);
  // Eigenvectors of [[2,1],[1,1]] (in the coordinates of the first two lattice vectors):
  // lambda: (1, lambda - 2), 1/lambda: (1, 1/lambda - 2); orthogonal.
  const double up = lambda - 2.0, down = 1.0 / lambda - 2.0;
  const double nu = std::sqrt(1.0 + up * up), nd = std::sqrt(1.0 + down * down);
  std::array<Vec3, 3> rows{};
  rows[stretch_axis] = {1.0 / nu, up / nu, 0.0};
  rows[compress_axis] = {1.0 / nd, down / nd, 0.0};
  rows[neutral] = {0.0, 0.0, 1.0};
  KraynikReineltLattice l;
  l.shape = rows_to_cell(rows);
  Vec3 unit;
  unit[stretch_axis] = std::log(lambda);
  unit[compress_axis] = -std::log(lambda);
  l.units = {unit};
  return l;
}

KraynikReineltLattice generalised_kraynik_reinelt() {
  Eigen::Matrix3d m1;
  m1 << 1, 1, 1, 1, 2, 2, 1, 2, 3;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m1);
  const Eigen::Vector3d w = eig.eigenvalues();  // ascending: 0.308, 0.643, 5.049
  std::array<Vec3, 3> rows{};
  Vec3 l1, l2;
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d v = eig.eigenvectors().col(axis);
    rows[axis] = {v(0), v(1), v(2)};
    l1[axis] = std::log(w(axis));
    l2[axis] = std::log(3.0 - 5.0 * w(axis) + w(axis) * w(axis));  // M2 = 3 I - 5 M1 + M1^2
  }
  KraynikReineltLattice l;
  l.shape = rows_to_cell(rows);
  l.units = {l1, l2};
  return l;
}

KraynikReineltLattice kraynik_reinelt_lattice(KraynikReineltFamily family, const Mat3& g) {
  const Vec3 e = diagonal_of(g);
  const double size = std::abs(e.x) + std::abs(e.y) + std::abs(e.z);
  if (!is_diagonal(g) || !(size > 0.0) || std::abs(e.x + e.y + e.z) > 1e-12 * size)
    throw std::invalid_argument(
        "Kraynik-Reinelt boundaries need a diagonal, traceless velocity gradient (an extensional flow)");
  if (family == KraynikReineltFamily::generalised) return generalised_kraynik_reinelt();
  int stretch = 0, compress = 0, neutral = 0;
  for (int k = 1; k < 3; ++k) {
    if (e[k] > e[stretch]) stretch = k;
    if (e[k] < e[compress]) compress = k;
  }
  neutral = 3 - stretch - compress;
  if (stretch == compress || std::abs(e[neutral]) > 1e-12 * size)
    throw std::invalid_argument(
        "planar Kraynik-Reinelt boundaries need planar extension (one axis without strain); "
        "use flow.boundaries = \"generalised-kraynik-reinelt\" for uniaxial, biaxial or other "
        "diagonal flows");
  return planar_kraynik_reinelt(stretch, compress);
}

KraynikReineltDeformation::KraynikReineltDeformation(const Box& initial, const Mat3& g,
                                                     std::vector<Vec3> units)
    : initial_(initial.lattice()), e_(diagonal_of(g)), units_(std::move(units)) {
  if (units_.empty() || units_.size() > 2)
    throw std::invalid_argument("a Kraynik-Reinelt cell needs one or two units");
  if (!is_diagonal(g)) throw std::invalid_argument("Kraynik-Reinelt boundaries need a diagonal gradient");
  // Inverse Gram matrix for the least-squares coefficients.
  if (units_.size() == 1) {
    gram_[0][0] = 1.0 / norm2(units_[0]);
  } else {
    const double a = norm2(units_[0]), b = dot(units_[0], units_[1]), c = norm2(units_[1]);
    const double det = a * c - b * b;
    gram_[0][0] = c / det;
    gram_[0][1] = gram_[1][0] = -b / det;
    gram_[1][1] = a / det;
  }
  // The flow must lie in the span of the units...
  Vec3 fit;
  {
    double p[2] = {dot(units_[0], e_), units_.size() > 1 ? dot(units_[1], e_) : 0.0};
    for (std::size_t k = 0; k < units_.size(); ++k) {
      double alpha = 0.0;
      for (std::size_t j = 0; j < units_.size(); ++j) alpha += gram_[k][j] * p[j];
      fit += alpha * units_[k];
    }
  }
  if (norm(fit - e_) > 1e-9 * norm(e_))
    throw std::invalid_argument(
        "this flow is not in the span of the cell's lattice automorphisms (planar Kraynik-Reinelt "
        "cells support planar extension only)");
  // ...and each unit an automorphism of the starting lattice.
  const Mat3 h_inv = inverse(initial_);
  for (std::size_t k = 0; k < units_.size(); ++k) {
    Mat3 d;
    for (int a = 0; a < 3; ++a) d(a, a) = std::exp(units_[k][a]);
    const Mat3 c = h_inv * d * initial_;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (std::abs(c(i, j) - std::round(c(i, j))) > 1e-6 * (1.0 + std::abs(c(i, j)))) {
          std::ostringstream msg;
          msg << "the starting cell is not a Kraynik-Reinelt lattice for this flow's axes (its "
                 "automorphism "
              << k + 1 << " has the non-integer entry " << c(i, j)
              << "); start from a fresh packing or from a run with the same boundaries";
          throw std::invalid_argument(msg.str());
        }
  }
}

CellState KraynikReineltDeformation::cell_at(double strain) const {
  const Vec3 d = strain * e_;
  CellState s;
  Vec3 r = d;
  double p[2] = {dot(units_[0], d), units_.size() > 1 ? dot(units_[1], d) : 0.0};
  for (std::size_t k = 0; k < units_.size(); ++k) {
    double alpha = 0.0;
    for (std::size_t j = 0; j < units_.size(); ++j) alpha += gram_[k][j] * p[j];
    const double n = std::floor(alpha);
    r -= n * units_[k];
    s.epoch.key[k] = std::int64_t(n);
  }
  Mat3 stretch;
  for (int a = 0; a < 3; ++a) stretch(a, a) = std::exp(r[a]);
  const ReducedBasis red = reduce_lattice(stretch * initial_);
  s.box = Box(red.lattice);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s.epoch.key[2 + 3 * i + j] = red.transform[i][j];
  return s;
}

}  // namespace rheodem
