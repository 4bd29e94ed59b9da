// Block averaging of correlated series and the window averages built on it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "observables/block_average.hpp"
#include "observables/window_average.hpp"

using namespace rheodem;

namespace {
// x_t = r x_{t-1} + e_t, var(e) = 1: var(x) = 1/(1 - r^2), and for n much longer than
// the correlation time var(mean) = var(x) (1 + r)/(1 - r) / n.
std::vector<double> ar1(double r, long n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<double> x(n);
  x[0] = g(rng) / std::sqrt(1 - r * r);
  for (long t = 1; t < n; ++t) x[t] = r * x[t - 1] + g(rng);
  return x;
}
}  // namespace

TEST(BlockAverage, StandardErrorOfACorrelatedSeriesMatchesItsClosedForm) {
  const double r = 0.9;
  const long n = 1 << 17;
  const double exact = std::sqrt(1.0 / (1 - r * r) * (1 + r) / (1 - r) / double(n));
  double mean_estimate = 0.0;
  const int trials = 8;
  for (int k = 0; k < trials; ++k) {
    const std::vector<double> x = ar1(r, n, 100 + k);
    const BlockEstimate b = block_average(x);
    EXPECT_TRUE(b.plateau);
    EXPECT_GE(b.block_length, 32);  // past the correlation time (1 + r)/(1 - r) = 19
    mean_estimate += b.sem / trials;
  }
  // One estimate scatters by ~1/sqrt(2 x blocks) ~ 5-10 %; the mean of 8 by ~3 %.
  EXPECT_NEAR(mean_estimate / exact, 1.0, 0.08);
}

TEST(BlockAverage, UncorrelatedSeriesKeepsTheNaiveError) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(5.0, 2.0);
  std::vector<double> x(4096);
  for (double& v : x) v = g(rng);
  const BlockEstimate b = block_average(x);
  EXPECT_NEAR(b.sem / (2.0 / 64.0), 1.0, 0.15);
  EXPECT_NEAR(b.mean, 5.0, 4 * b.sem);
}

TEST(WindowAverage, ReportsTheBlockedErrorOfEachColumnInsideTheWindow) {
  // Column 0 is the strain; column 1 an AR(1) series inside the window [1, 3] and a
  // huge offset outside it, which must not leak into mean or error.
  const std::vector<double> x = ar1(0.8, 20000, 3);
  std::vector<std::vector<double>> rows;
  for (int k = 0; k < 99; ++k) rows.push_back({0.01 * k, 1e6});        // strain 0 .. 0.98
  for (long k = 0; k < 20000; ++k) rows.push_back({1.0 + 1e-4 * double(k), x[k]});  // .. 2.9999
  for (int k = 0; k < 50; ++k) rows.push_back({3.01 + 0.01 * k, 1e6});  // 3.01 ..
  const WindowAverage w = window_average(rows, {"strain", "value"}, 0, 1.0, 3.0);
  const std::vector<double> inside(x.begin(), x.begin() + long(w.rows));
  const BlockEstimate b = block_average(inside);
  ASSERT_EQ(w.rows, 20000);
  EXPECT_LT(std::abs(w.columns[1].mean), 1.0);
  EXPECT_NEAR(w.columns[1].sem, b.sem, 0.2 * b.sem);
  EXPECT_TRUE(w.columns[1].converged);
  const double exact = std::sqrt(1.0 / (1 - 0.64) * 1.8 / 0.2 / 20000.0);
  EXPECT_NEAR(w.columns[1].sem / exact, 1.0, 0.25);
}
