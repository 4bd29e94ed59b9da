#include "neighbours/pair_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/parallel.hpp"
#include "core/sparse_mat3.hpp"
#include "core/vec3_lanes.hpp"
#include "neighbours/cell_list.hpp"

namespace rheodem {

int PairList::owner(int pair) const {
  const auto it = std::upper_bound(first.begin(), first.end(), pair);
  return int(it - first.begin()) - 1;
}

double NeighbourList::cell_size(const std::vector<double>& radius) const {
  const double max_radius = radius.empty() ? 0.0 : *std::max_element(radius.begin(), radius.end());
  return 2.0 * max_radius + range_ + skin_;
}

void NeighbourList::build(const Box& box, const std::vector<Vec3>& x,
                          const std::vector<double>& radius) {
  const int n = int(x.size());
  max_list_range_ = cell_size(radius);
  for (int k = 0; k < 3; ++k) {
    if (box.plane_width(k) < minimum_cell_width(max_list_range_)) {
      std::ostringstream msg;
      msg << "periodic cell too small for the neighbour list: width " << box.plane_width(k)
          << " along lattice vector " << k << " is below 2 x the list range "
          << max_list_range_ << " (use more particles or a less elongated cell)";
      throw std::runtime_error(msg.str());
    }
  }
  const CellList cl = bin_particles(box, x, max_list_range_);
  const auto& nc = cl.cells;

  // Cell coordinates of each cell index.
  auto coords = [&](int c) {
    return std::array<int, 3>{c / (nc[1] * nc[2]), (c / nc[2]) % nc[1], c % nc[2]};
  };

  // Visits the candidate partners j > i with their images, in a fixed order.
  auto scan = [&](int i, auto&& emit) {
    const auto ci = coords(cl.cell_of[i]);
    for (int da = -1; da <= 1; ++da)
      for (int db = -1; db <= 1; ++db)
        for (int dc = -1; dc <= 1; ++dc) {
          const int d[3] = {da, db, dc};
          int cc[3];
          Image img{};
          for (int k = 0; k < 3; ++k) {
            cc[k] = ci[k] + d[k];
            if (cc[k] < 0) {
              cc[k] += nc[k];
              img[k] = -1;
            } else if (cc[k] >= nc[k]) {
              cc[k] -= nc[k];
              img[k] = 1;
            }
          }
          const int c = cl.index(cc[0], cc[1], cc[2]);
          const Vec3 shift = box.shift(img);
          for (int m = cl.start[c]; m < cl.start[c + 1]; ++m) {
            const int j = cl.members[m];
            if (j <= i) continue;
            const Vec3 r = x[i] - (x[j] + shift);
            const double rc = radius[i] + radius[j] + range_ + skin_;
            if (norm2(r) < rc * rc) emit(j, img);
          }
        }
  };

  PairList& pl = pairs_;
  pl.first.assign(n + 1, 0);
#pragma omp parallel for schedule(dynamic, 64)
  for (int i = 0; i < n; ++i) {
    int count = 0;
    scan(i, [&](int, const Image&) { ++count; });
    pl.first[i + 1] = count;
  }
  for (int i = 0; i < n; ++i) pl.first[i + 1] += pl.first[i];
  const int npairs = pl.first[n];
  pl.partner.resize(npairs);
  pl.image.resize(npairs);
#pragma omp parallel for schedule(dynamic, 64)
  for (int i = 0; i < n; ++i) {
    int p = pl.first[i];
    scan(i, [&](int j, const Image& img) {
      pl.partner[p] = j;
      pl.image[p] = img;
      ++p;
    });
  }
  // Reverse index: the pairs in which each particle is the second member.
  pl.rev_first.assign(n + 1, 0);
  for (int p = 0; p < npairs; ++p) ++pl.rev_first[pl.partner[p] + 1];
  for (int i = 0; i < n; ++i) pl.rev_first[i + 1] += pl.rev_first[i];
  pl.rev_pair.resize(npairs);
  std::vector<int> fill(pl.rev_first.begin(), pl.rev_first.end() - 1);
  for (int p = 0; p < npairs; ++p) pl.rev_pair[fill[pl.partner[p]]++] = p;

  x_ref_ = x;
  box_ref_ = box;
  ++builds_;
}

namespace {
// The largest |x_i - D x_ref_i|^2 over some particles, and whether one of them is NaN (a
// NaN compares false, and OpenMP's max may drop it when it combines the threads' maxima:
// it is counted apart, so that a blown-up run is reported).
struct LargestDisplacement {
  double max2 = 0.0;
  bool nan = false;
  double value() const { return nan ? std::numeric_limits<double>::quiet_NaN() : max2; }
};

// Particles [begin, end) one at a time (on one thread for a few: the lanes' last three).
template <class M>
void largest_one_at_a_time(const std::vector<Vec3>& x, const std::vector<Vec3>& x_ref, const M& d, int begin,
                           int end, LargestDisplacement& out) {
  double max2 = out.max2;
  bool nan = out.nan;
  in_parallel(
      [&] {
#pragma omp for reduction(max : max2) reduction(|| : nan) schedule(static)
        for (int i = begin; i < end; ++i) {
          const double u2 = norm2(x[i] - d * x_ref[i]);
          max2 = u2 > max2 ? u2 : max2;
          nan = nan || std::isnan(u2);
        }
      },
      end - begin);
  out = {max2, nan};
}

// The same for the first 4 * groups particles, four at a time in AVX lanes (a maximum
// does not depend on the order it is taken in): each thread's part of a worksharing loop
// (run it in in_parallel), combined into `out`.
[[gnu::target("avx2")]] void largest_in_lanes(const std::vector<Vec3>& x, const std::vector<Vec3>& x_ref,
                                              const DiagonalPlusXY& d, int groups, LargestDisplacement& out) {
  Lanes m{};
  LanesMask bad{};
#pragma omp for schedule(static) nowait
  for (int b = 0; b < groups; ++b) {
    const int i = 4 * b;
    const Lanes u2 = norm2(load_lanes(&x[i], &x[i + 1], &x[i + 2], &x[i + 3]) -
                           d * load_lanes(&x_ref[i], &x_ref[i + 1], &x_ref[i + 2], &x_ref[i + 3]));
    m = u2 > m ? u2 : m;
    bad |= u2 != u2;
  }
  double max2 = 0.0;
  for (int s = 0; s < 4; ++s) max2 = m[s] > max2 ? m[s] : max2;
  const bool nan = lane_bits(bad) != 0;
#pragma omp critical(rheodem_largest_displacement)
  out = {std::max(out.max2, max2), out.nan || nan};
}

double largest_displacement2(const std::vector<Vec3>& x, const std::vector<Vec3>& x_ref, const Mat3& d) {
  const int n = int(x.size());
  LargestDisplacement out;
  if (!is_diagonal_plus_xy(d)) {
    largest_one_at_a_time(x, x_ref, d, 0, n, out);
  } else if (!cpu_has_avx2()) {
    largest_one_at_a_time(x, x_ref, DiagonalPlusXY(d), 0, n, out);
  } else {
    in_parallel([&] { largest_in_lanes(x, x_ref, DiagonalPlusXY(d), n / 4, out); });
    largest_one_at_a_time(x, x_ref, DiagonalPlusXY(d), 4 * (n / 4), n, out);
  }
  return out.value();
}
}  // namespace

bool NeighbourList::needs_rebuild(const Box& box, const std::vector<Vec3>& x,
                                  double* max_displacement) const {
  const Mat3 d = box.lattice() * box_ref_.inverse_lattice();
  double strain2 = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const double e = d(a, b) - (a == b ? 1.0 : 0.0);
      strain2 += e * e;
    }
  const double max2 = largest_displacement2(x, x_ref_, d);
  const double umax = std::sqrt(max2);
  if (max_displacement) *max_displacement = umax;
  return !(2.0 * umax + std::sqrt(strain2) * max_list_range_ <= skin_);
}

std::vector<ReferencePair> brute_force_pairs(const Box& box, const std::vector<Vec3>& x,
                                             const std::vector<double>& radius,
                                             double cutoff) {
  std::vector<ReferencePair> out;
  const int n = int(x.size());
  const int reach = 2;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int a = -reach; a <= reach; ++a)
        for (int b = -reach; b <= reach; ++b)
          for (int c = -reach; c <= reach; ++c) {
            const Image img{a, b, c};
            const Vec3 r = x[i] - (x[j] + box.shift(img));
            const double rc = radius[i] + radius[j] + cutoff;
            if (norm2(r) < rc * rc) out.push_back({i, j, img});
          }
  return out;
}

}  // namespace rheodem
