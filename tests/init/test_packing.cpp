// The initial random packing: exact phi, equal numbers of each size, overlap below
// the tolerance, deterministic for a seed and independent of the thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include "init/packing.hpp"
#include "neighbours/pair_list.hpp"

using namespace rheodem;

namespace {
PackingSpec spec(double phi, std::uint64_t seed = 3, int n = 500) {
  PackingSpec s;
  s.n = n;
  s.phi = phi;
  s.seed = seed;
  s.overlap_tolerance = 1e-4;
  return s;
}

double brute_max_overlap(const PackingResult& r) {
  double m = 0;
  for (const auto& p : brute_force_pairs(r.box, r.particles.position, r.particles.radius, 0.0)) {
    const Vec3 d = r.particles.position[p.i] - r.particles.position[p.j] - r.box.shift(p.image);
    const double a1 = r.particles.radius[p.i], a2 = r.particles.radius[p.j];
    m = std::max(m, (a1 + a2 - norm(d)) / std::min(a1, a2));
  }
  return m;
}
}  // namespace

TEST(Packing, MeetsPhiAndTheOverlapTolerance) {
  const PackingResult r = random_packing(spec(0.55));
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(solid_volume(r.particles) / r.box.volume(), 0.55, 1e-12);
  int small = 0;
  for (std::size_t i = 0; i < r.particles.size(); ++i) {
    small += r.particles.type[i] == 1;
    EXPECT_DOUBLE_EQ(r.particles.radius[i], r.particles.type[i] == 1 ? 0.5 : 0.7);
  }
  EXPECT_EQ(small, 250);
  EXPECT_LT(r.max_overlap, 1e-4);
  EXPECT_NEAR(brute_max_overlap(r), r.max_overlap, 1e-12);
  for (const Vec3& x : r.particles.position) {
    const Vec3 s = r.box.to_fractional(x);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(s[k], 0.0);
      EXPECT_LT(s[k], 1.0);
    }
  }
}

TEST(Packing, ReachesPhi066WithASmallReportedOverlap) {
  const PackingResult r = random_packing(spec(0.66, 1, 400));
  EXPECT_NEAR(solid_volume(r.particles) / r.box.volume(), 0.66, 1e-12);
  // Above random close packing (~0.65 for this mixture) overlaps cannot vanish.
  EXPECT_GT(r.max_overlap, 1e-4);
  EXPECT_LT(r.max_overlap, 0.1);
  EXPECT_NEAR(brute_max_overlap(r), r.max_overlap, 1e-12);
}

TEST(Packing, IsDeterministicForASeedAndThreadCount) {
  omp_set_num_threads(1);
  const PackingResult a = random_packing(spec(0.6, 8));
  omp_set_num_threads(2);
  const PackingResult b = random_packing(spec(0.6, 8));
  const PackingResult c = random_packing(spec(0.6, 9));
  EXPECT_EQ(a.particles.position.size(), b.particles.position.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    EXPECT_EQ(a.particles.position[i].x, b.particles.position[i].x);
    EXPECT_EQ(a.particles.position[i].y, b.particles.position[i].y);
    EXPECT_EQ(a.particles.position[i].z, b.particles.position[i].z);
  }
  EXPECT_NE(a.particles.position[0].x, c.particles.position[0].x);
}
