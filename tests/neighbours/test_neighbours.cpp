// The cell-list Verlet list against brute force over all images, in strongly tilted
// cells, and the rebuild criterion: while it says "valid", no interacting pair is
// missing, however the cell deforms.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <tuple>

#include "box/deformation.hpp"
#include "state/wrap.hpp"
#include "neighbours/cell_list.hpp"
#include "neighbours/pair_list.hpp"
#include "neighbours/spatial_order.hpp"

using namespace rheodem;

namespace {
using Key = std::tuple<int, int, int, int, int>;

std::set<Key> listed(const PairList& l) {
  std::set<Key> s;
  for (int i = 0; i + 1 < int(l.first.size()); ++i)
    for (int q = l.first[i]; q < l.first[i + 1]; ++q)
      s.insert({i, l.partner[q], l.image[q][0], l.image[q][1], l.image[q][2]});
  return s;
}

struct Cloud {
  std::vector<Vec3> x;
  std::vector<double> r;
};

Cloud random_cloud(const Box& b, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Cloud c;
  for (int i = 0; i < n; ++i) {
    c.x.push_back(b.to_cartesian({u(rng), u(rng), u(rng)}));
    c.r.push_back(i % 2 ? 0.7 : 0.5);
  }
  return c;
}
}  // namespace

TEST(NeighbourList, EqualsBruteForceInStronglyTiltedCells) {
  for (double tilt : {0.0, 0.49, -0.5}) {
    const Box b = Box::triclinic(9, 8, 10, tilt * 9, 0.3 * 9, -0.4 * 8);
    const Cloud c = random_cloud(b, 500, 17);
    const double range = 0.025, skin = 0.1;
    NeighbourList nl(range, skin);
    nl.build(b, c.x, c.r);
    std::set<Key> want;
    for (const auto& p : brute_force_pairs(b, c.x, c.r, range + skin))
      want.insert({p.i, p.j, p.image[0], p.image[1], p.image[2]});
    EXPECT_GT(want.size(), 100u);
    EXPECT_EQ(listed(nl.pairs()), want) << "tilt " << tilt;
    // The most pairs one particle owns, counted from the brute-force pairs.
    std::vector<int> owned(500, 0);
    for (const Key& k : want) ++owned[std::size_t(std::get<0>(k))];
    EXPECT_EQ(nl.pairs().most_owned, *std::max_element(owned.begin(), owned.end())) << "tilt " << tilt;
    // Reverse index: every pair appears once under its second particle.
    std::vector<int> seen(nl.pairs().size(), 0);
    for (int j = 0; j < 500; ++j)
      for (int m = nl.pairs().rev_first[j]; m < nl.pairs().rev_first[j + 1]; ++m) {
        EXPECT_EQ(nl.pairs().partner[nl.pairs().rev_pair[m]], j);
        ++seen[nl.pairs().rev_pair[m]];
      }
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
  }
}

// A very dilute system gets thicker cells, at most max(1e5, 64 N) of them (memory linear
// in N), and still lists every pair: here 60 spheres clumped across a corner of a cell
// 400 long, whose uncapped grid would hold ~1.8e7 cells.
TEST(NeighbourList, ThickCellsOfADiluteSystemStillListEveryPair) {
  const Box b = Box::triclinic(400, 400, 400, 0, 0, 0);
  const double range = 0.025, skin = 0.1;
  const double thinnest = 2 * 0.7 + range + skin;
  const auto uncapped = cell_counts(b, thinnest);
  EXPECT_GT(double(uncapped[0]) * uncapped[1] * uncapped[2], 1e7);
  const auto capped = cell_counts(b, thinnest, 1e5);
  EXPECT_LE(double(capped[0]) * capped[1] * capped[2], 1e5);
  EXPECT_GE(b.plane_width(0) / capped[0], thinnest);  // still at least a range thick
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.006, 0.006);  // fractional: +-2.4 around a corner
  Cloud c;
  for (int i = 0; i < 60; ++i) {
    Vec3 s{u(rng), u(rng), u(rng)};
    for (int k = 0; k < 3; ++k) s[k] -= std::floor(s[k]);
    c.x.push_back(b.to_cartesian(s));
    c.r.push_back(i % 2 ? 0.7 : 0.5);
  }
  NeighbourList nl(range, skin);
  nl.build(b, c.x, c.r);
  std::set<Key> want;
  for (const auto& p : brute_force_pairs(b, c.x, c.r, range + skin))
    want.insert({p.i, p.j, p.image[0], p.image[1], p.image[2]});
  EXPECT_GT(want.size(), 20u);  // pairs across the corner's periodic images too
  EXPECT_EQ(listed(nl.pairs()), want);
}

// Particles sorted along the cells, as the simulation keeps them: the build passes over
// the cells whose members all come before i, which must not lose a pair (brute force);
// and the list, its order included, is the same for any number of threads (each thread
// lists a range of particles; the first in place, the others' placed after it).
TEST(NeighbourList, SortedParticlesListEveryPairInTheSameOrderForAnyThreadCount) {
  const Box b = Box::triclinic(12, 11, 13, 0.4 * 12, 0.2 * 12, -0.3 * 11);
  Cloud c = random_cloud(b, 1500, 31);
  const double range = 0.025, skin = 0.1;
  NeighbourList sorter(range, skin);
  const std::vector<int> order = spatial_order(b, c.x, sorter.cell_size(c.r));
  Cloud sorted;
  for (int k : order) {
    sorted.x.push_back(c.x[k]);
    sorted.r.push_back(c.r[k]);
  }
  std::set<Key> want;
  for (const auto& p : brute_force_pairs(b, sorted.x, sorted.r, range + skin))
    want.insert({p.i, p.j, p.image[0], p.image[1], p.image[2]});
  ASSERT_GT(want.size(), 1000u);
  const int saved = omp_get_max_threads();
  PairList one;
  for (int threads : {1, 2, 3, 5}) {
    omp_set_num_threads(threads);
    NeighbourList nl(range, skin);
    nl.build(b, sorted.x, sorted.r);
    nl.build(b, sorted.x, sorted.r);  // a second build reuses the first's storage
    const PairList& l = nl.pairs();
    EXPECT_EQ(listed(l), want) << threads << " threads";
    if (threads == 1) {
      one = l;
      continue;
    }
    EXPECT_EQ(l.first, one.first) << threads << " threads";
    EXPECT_EQ(l.partner, one.partner) << threads << " threads";
    ASSERT_EQ(l.image.size(), one.image.size());
    for (std::size_t q = 0; q < l.image.size(); ++q)
      ASSERT_EQ(l.image[q].code(), one.image[q].code()) << threads << " threads, pair " << q;
    EXPECT_EQ(l.rev_pair, one.rev_pair) << threads << " threads";
  }
  omp_set_num_threads(saved);
}

TEST(NeighbourList, NoInteractingPairIsMissedWhileTheListIsDeclaredValid) {
  const Box b0 = Box::triclinic(9, 9, 9);
  const ShearDeformation def(b0);
  Cloud c = random_cloud(b0, 400, 23);
  const double range = 0.025, skin = 0.15;
  NeighbourList nl(range, skin);
  nl.build(b0, c.x, c.r);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> jitter(0.0, 0.002);
  const Mat3 grad = [] {
    Mat3 g;
    g(0, 1) = 1.0;
    return g;
  }();
  int checks = 0, rebuilds = 0;
  CellEpoch epoch;
  for (int step = 1; step <= 400; ++step) {
    const double strain = 0.002 * step;
    const Box b = def.box_at(strain);
    for (auto& x : c.x) x += Vec3{grad(0, 1) * 0.002 * x.y + jitter(rng), jitter(rng), jitter(rng)};
    if (!(def.epoch_at(strain) == epoch) || nl.needs_rebuild(b, c.x)) {
      epoch = def.epoch_at(strain);
      Particles p;
      for (std::size_t i = 0; i < c.x.size(); ++i) p.add(c.x[i], c.r[i], 1, 1.0);
      wrap_particles(b, grad, p);
      c.x = p.position;
      nl.build(b, c.x, c.r);
      ++rebuilds;
      continue;
    }
    if (step % 4 != 0) continue;
    // Every pair within the interaction range (without skin) must be listed, with its image.
    const auto have = listed(nl.pairs());
    for (const auto& p : brute_force_pairs(b, c.x, c.r, range)) {
      ASSERT_TRUE(have.count({p.i, p.j, p.image[0], p.image[1], p.image[2]}))
          << "pair " << p.i << "-" << p.j << " missing at step " << step;
      ++checks;
    }
  }
  EXPECT_GT(rebuilds, 2);
  EXPECT_GT(checks, 300);
}

TEST(NeighbourList, RefusesACellTooSmallForTheInteractionRange) {
  const Box b = Box::triclinic(3, 3, 3);
  const Cloud c = random_cloud(b, 10, 1);
  NeighbourList nl(0.025, 0.1);
  EXPECT_THROW(nl.build(b, c.x, c.r), std::runtime_error);
}

// A listed pair keeps its image in one byte: all 27 neighbouring images come back as
// they went in, each under its own code, and the default is no image.
TEST(NeighbourList, PairImageKeepsEveryNeighbouringImageInOneByte) {
  static_assert(sizeof(PairImage) == 1);
  std::set<int> codes;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c) {
        const Image n{a, b, c};
        const PairImage m(n);
        EXPECT_EQ(Image(m), n);
        EXPECT_EQ(m[0], a);
        EXPECT_EQ(m[1], b);
        EXPECT_EQ(m[2], c);
        codes.insert(m.code());
      }
  EXPECT_EQ(codes.size(), 27u);
  EXPECT_EQ(*codes.begin(), 0);
  EXPECT_EQ(*codes.rbegin(), 26);
  EXPECT_EQ(Image(PairImage{}), (Image{0, 0, 0}));
}

TEST(SpatialOrder, IsAPermutationThatPutsNeighboursNextToEachOther) {
  // 3000 random points in a tilted cell of side L = 20: consecutive points of a
  // random order are ~0.5 L apart (periodic mean distance in a cube); along the
  // Morton curve over bins of side 1.3 they are within a few bins.
  const Box box = Box::triclinic(20, 20, 20, 6.0, 0.0, 0.0);
  const Cloud c = random_cloud(box, 3000, 9);
  const std::vector<int> order = spatial_order(box, c.x, 1.3);
  ASSERT_EQ(order.size(), c.x.size());
  std::vector<int> seen(order.size(), 0);
  for (int k : order) ++seen[k];
  for (int s : seen) ASSERT_EQ(s, 1);
  const std::vector<int> inverse = inverse_permutation(order);
  for (std::size_t k = 0; k < order.size(); ++k) ASSERT_EQ(inverse[order[k]], int(k));
  double sorted = 0.0, unsorted = 0.0;
  for (std::size_t k = 1; k < order.size(); ++k) {
    sorted += norm(box.minimum_image(c.x[order[k]], c.x[order[k - 1]]));
    unsorted += norm(box.minimum_image(c.x[k], c.x[k - 1]));
  }
  sorted /= double(order.size() - 1);
  unsorted /= double(order.size() - 1);
  EXPECT_GT(unsorted, 0.4 * 20);
  EXPECT_LT(sorted, 0.15 * 20);
}

// The rebuild test's largest displacement is the largest over every particle, whichever
// particle it is (with AVX2 the particles are taken four at a time and the last n % 4 one
// at a time), and a NaN position makes it NaN (a blown-up run is reported, not hidden).
TEST(NeighbourList, LargestDisplacementIsOverEveryParticleAndANaNWins) {
  const Box b = Box::triclinic(8.0, 8.0, 8.0);
  const int n = 203;  // 50 groups of four and three more
  const Cloud c = random_cloud(b, n, 17);
  NeighbourList nl(0.1, 0.4);
  nl.build(b, c.x, c.r);
  for (int moved : {0, 1, 101, 199, 200, 202}) {
    std::vector<Vec3> x = nl.reference_positions();
    for (int i = 0; i < n; ++i) x[i] += Vec3{1e-3, 0.0, 0.0} * (1.0 + 1e-3 * i);  // all move a little
    x[moved] += Vec3{0.0, 0.03, 0.04};                                          // one moves 0.05 more
    const Vec3 u = x[moved] - nl.reference_positions()[moved];
    double umax = 0.0;
    EXPECT_FALSE(nl.needs_rebuild(b, x, &umax));
    EXPECT_EQ(umax, norm(u)) << "particle " << moved;
    x[moved].y = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(nl.needs_rebuild(b, x, &umax));
    EXPECT_TRUE(std::isnan(umax)) << "particle " << moved;
  }
}
