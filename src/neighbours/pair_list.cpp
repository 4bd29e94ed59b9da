#include "neighbours/pair_list.hpp"

#include <algorithm>
#include <array>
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

  // The shift of each of the 27 images a listed pair can have, by its code (PairImage).
  std::array<Vec3, 27> shift_of{};
  for (int code = 0; code < 27; ++code) shift_of[code] = box.shift(Image(PairImage::from_code(code)));

  // Everything the scan reads, in locals: it stores bytes (the images), which may alias
  // any object, so values reached through references would be loaded again after each.
  const int n_of[3] = {nc[0], nc[1], nc[2]};
  const int nc1 = n_of[1], nc2 = n_of[2];
  const int* const start = cl.start.data();
  const int* const members = cl.members.data();
  const int* const cell_of = cl.cell_of.data();
  const Vec3* const xp = x.data();
  const double* const rad = radius.data();
  const double range = range_, skin = skin_;
  const Vec3* const shifts = shift_of.data();

  // Visits the candidate partners j > i with their images, in a fixed order (the cells of
  // the 3 x 3 x 3 stencil, each cell's members ascending). A cell whose last member is
  // not above i holds no partner of i and is passed over without reading its members:
  // particles sorted along the cells (as the simulation keeps them) find about half of
  // their 27 cells so.
  auto scan = [&](int i, auto&& emit) {
    const int c_i = cell_of[i];
    const int ci[3] = {c_i / (nc1 * nc2), (c_i / nc2) % nc1, c_i % nc2};
    const Vec3 x_i = xp[i];
    const double a_i = rad[i];
    for (int da = -1; da <= 1; ++da)
      for (int db = -1; db <= 1; ++db)
        for (int dc = -1; dc <= 1; ++dc) {
          const int d[3] = {da, db, dc};
          int cc[3];
          Image img{};
          for (int k = 0; k < 3; ++k) {
            cc[k] = ci[k] + d[k];
            img[k] = cc[k] < 0 ? -1 : cc[k] >= n_of[k] ? 1 : 0;
            cc[k] -= img[k] * n_of[k];
          }
          const int c = (cc[0] * nc1 + cc[1]) * nc2 + cc[2];
          const int begin = start[c], end = start[c + 1];
          if (begin == end || members[end - 1] <= i) continue;
          const int code = PairImage(img).code();
          const Vec3 shift = shifts[code];
          for (int m = begin; m < end; ++m) {
            const int j = members[m];
            if (j <= i) continue;
            const Vec3 r = x_i - (xp[j] + shift);
            const double rc = a_i + rad[j] + range + skin;
            if (norm2(r) < rc * rc) emit(j, code);
          }
        }
  };

  // One pass over the particles: each thread lists the pairs of its contiguous range in
  // order; the first thread's range begins at particle 0 and is listed in place, the
  // others' in buffers placed after it (the same list for any number of threads; with one
  // thread no buffer at all, so the list's peak memory is its own).
  PairList& pl = pairs_;
  pl.first.assign(n + 1, 0);
  const int threads = omp_get_max_threads();
  const std::size_t expected = std::size_t(1.05 * double(pl.partner.size())) + 64;
  pl.partner.clear();
  pl.image.clear();
  pl.partner.reserve(expected);
  pl.image.reserve(expected);
  std::vector<std::vector<int>> other_partner(threads);
  std::vector<std::vector<PairImage>> other_image(threads);
  bool misplaced = false;
  in_parallel(
      [&] {
        const int t = omp_get_thread_num();
        std::vector<int>& own_partner = t == 0 ? pl.partner : other_partner[t];
        std::vector<PairImage>& own_image = t == 0 ? pl.image : other_image[t];
        if (t > 0) {
          own_partner.reserve(expected / threads + 64);
          own_image.reserve(expected / threads + 64);
        }
        int begin = -1;
#pragma omp for schedule(static)
        for (int i = 0; i < n; ++i) {
          if (begin < 0) begin = i;
          const int before = int(own_partner.size());
          scan(i, [&](int j, int code) {
            own_partner.push_back(j);
            own_image.push_back(PairImage::from_code(code));
          });
          pl.first[i + 1] = int(own_partner.size()) - before;
        }
        // (OpenMP's static schedule gives thread 0 the first range; the loop's end is a barrier.)
        if (t == 0 && begin > 0) misplaced = true;
#pragma omp single
        {
          pl.most_owned = 0;
          for (int i = 0; i < n; ++i) {
            pl.most_owned = std::max(pl.most_owned, pl.first[i + 1]);
            pl.first[i + 1] += pl.first[i];
          }
          pl.partner.resize(pl.first[n]);
          pl.image.resize(pl.first[n]);
        }
        if (t > 0 && begin >= 0) {
          std::copy(own_partner.begin(), own_partner.end(), pl.partner.begin() + pl.first[begin]);
          std::copy(own_image.begin(), own_image.end(), pl.image.begin() + pl.first[begin]);
        }
      },
      n);
  if (misplaced) throw std::logic_error("NeighbourList::build: the first thread's range does not begin at particle 0");
  const int npairs = pl.first[n];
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
