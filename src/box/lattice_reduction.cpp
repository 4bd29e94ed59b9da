#include "box/lattice_reduction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rheodem {

IntMat3 int_identity() {
  IntMat3 u{};
  for (int k = 0; k < 3; ++k) u[k][k] = 1;
  return u;
}

IntMat3 operator*(const IntMat3& a, const IntMat3& b) {
  IntMat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}

std::int64_t determinant(const IntMat3& a) {
  return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
         a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
         a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

Mat3 to_real(const IntMat3& a) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = double(a[i][j]);
  return r;
}

namespace {

// A basis as three column vectors with the integer columns that produce them.
struct Basis {
  std::array<Vec3, 3> b;
  std::array<std::array<std::int64_t, 3>, 3> u;  // u[k] = column k of U

  void add(int k, int j, std::int64_t c) {  // b_k += c b_j
    b[k] += double(c) * b[j];
    for (int r = 0; r < 3; ++r) u[k][r] += c * u[j][r];
  }
  void swap(int i, int j) {
    std::swap(b[i], b[j]);
    std::swap(u[i], u[j]);
  }
  void negate(int k) {
    b[k] = -b[k];
    for (auto& v : u[k]) v = -v;
  }
};

void lll(Basis& s) {
  const double delta = 0.99;
  int k = 1;
  for (int guard = 0; k < 3; ++guard) {
    if (guard > 100000) throw std::runtime_error("lattice reduction did not converge");
    // Gram-Schmidt of the current basis.
    std::array<Vec3, 3> g;
    double mu[3][3] = {};
    for (int i = 0; i < 3; ++i) {
      g[i] = s.b[i];
      for (int j = 0; j < i; ++j) {
        mu[i][j] = dot(s.b[i], g[j]) / norm2(g[j]);
        g[i] -= mu[i][j] * g[j];
      }
    }
    for (int j = k - 1; j >= 0; --j) {
      const double q = std::round(mu[k][j]);
      if (q != 0.0) {
        s.add(k, j, -std::int64_t(q));
        for (int l = 0; l <= j; ++l) mu[k][l] -= q * (l == j ? 1.0 : mu[j][l]);
      }
    }
    if (norm2(g[k]) >= (delta - mu[k][k - 1] * mu[k][k - 1]) * norm2(g[k - 1])) {
      ++k;
    } else {
      s.swap(k, k - 1);
      k = std::max(k - 1, 1);
    }
  }
}

void sort_by_length(Basis& s) {
  // Stable insertion sort: equal lengths keep their order.
  for (int i = 1; i < 3; ++i)
    for (int j = i; j > 0 && norm2(s.b[j]) < norm2(s.b[j - 1]); --j) s.swap(j, j - 1);
}

// Shortens any vector by small combinations of the other two until none shortens.
void greedy(Basis& s) {
  for (int pass = 0;; ++pass) {
    if (pass > 1000) throw std::runtime_error("lattice reduction did not converge");
    sort_by_length(s);
    bool changed = false;
    for (int k = 0; k < 3; ++k) {
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      double best = norm2(s.b[k]);
      int bi = 0, bj = 0;
      for (int ci = -2; ci <= 2; ++ci)
        for (int cj = -2; cj <= 2; ++cj) {
          if (ci == 0 && cj == 0) continue;
          const double l2 = norm2(s.b[k] + double(ci) * s.b[i] + double(cj) * s.b[j]);
          // Strict improvement beyond rounding, so the loop terminates.
          if (l2 < best * (1.0 - 1e-12)) {
            best = l2;
            bi = ci;
            bj = cj;
          }
        }
      if (bi != 0 || bj != 0) {
        s.add(k, i, bi);
        s.add(k, j, bj);
        changed = true;
      }
    }
    if (!changed) return;
  }
}

// Index of the component of largest magnitude (the first of equal ones).
int dominant(const Vec3& v) {
  int m = 0;
  for (int c = 1; c < 3; ++c)
    if (std::abs(v[c]) > std::abs(v[m]) * (1.0 + 1e-12)) m = c;
  return m;
}

}  // namespace

ReducedBasis reduce_lattice(const Mat3& h) {
  Basis s;
  for (int k = 0; k < 3; ++k) {
    s.b[k] = {h(0, k), h(1, k), h(2, k)};
    s.u[k] = {0, 0, 0};
    s.u[k][k] = 1;
  }
  if (!(determinant(h) > 0.0)) throw std::invalid_argument("lattice reduction needs a positive volume");
  lll(s);
  greedy(s);
  for (int k = 0; k < 2; ++k)
    if (s.b[k][dominant(s.b[k])] < 0.0) s.negate(k);
  if (dot(cross(s.b[0], s.b[1]), s.b[2]) < 0.0) s.negate(2);
  ReducedBasis r;
  for (int k = 0; k < 3; ++k)
    for (int c = 0; c < 3; ++c) {
      r.lattice(c, k) = s.b[k][c];
      r.transform[c][k] = s.u[k][c];
    }
  return r;
}

double smallest_plane_width(const Mat3& h) {
  const double v = std::abs(determinant(h));
  double w = INFINITY;
  for (int k = 0; k < 3; ++k) {
    const Vec3 a{h(0, (k + 1) % 3), h(1, (k + 1) % 3), h(2, (k + 1) % 3)};
    const Vec3 b{h(0, (k + 2) % 3), h(1, (k + 2) % 3), h(2, (k + 2) % 3)};
    w = std::min(w, v / norm(cross(a, b)));
  }
  return w;
}

}  // namespace rheodem
