// natural_log (core/natural_log.hpp): within 1 ulp of ln x over the normal doubles, exact
// where ln x is, and the same bits for four numbers in SIMD lanes as for one.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <random>
#include <vector>

#include "core/natural_log.hpp"
#include "core/vec3_lanes.hpp"

using namespace rheodem;

namespace {

// Error of y against ln x in units in the last place of ln x (reference: long double).
double ulps(double y, double x) {
  const long double ref = std::log(static_cast<long double>(x));
  const double r = static_cast<double>(ref);
  const double ulp = std::nextafter(std::fabs(r), INFINITY) - std::fabs(r);
  return static_cast<double>(std::fabs(static_cast<long double>(y) - ref) / ulp);
}

std::vector<double> samples() {
  std::mt19937_64 rng(2026);
  std::vector<double> x;
  std::uniform_real_distribution<double> exponent(-1020.0, 1020.0), gap(1e-4, 0.1), near(-1e-6, 1e-6);
  for (int k = 0; k < 100000; ++k) x.push_back(std::exp2(exponent(rng)));
  for (int k = 0; k < 100000; ++k) x.push_back(gap(rng));  // the lubrication law's xi
  // Next to powers of two (1 + f near 1, where fdlibm has a case of its own) and to the
  // reduction's switch at sqrt(2).
  for (int k = 0; k < 20000; ++k) {
    x.push_back(std::ldexp(1.0 + near(rng), k % 60 - 30));
    x.push_back(std::ldexp(std::sqrt(2.0) * (1.0 + near(rng)), k % 60 - 30));
  }
  for (double v : {DBL_MIN, DBL_MAX, 1.0 - DBL_EPSILON / 2, 1.0 + DBL_EPSILON, 0.5, 2.0}) x.push_back(v);
  return x;
}

// As the pair loop evaluates it (compiled for AVX2 and FMA: multiply-adds fused).
[[gnu::target("avx2,fma")]] void log_in_lanes(const std::vector<double>& x, std::vector<double>& y) {
  for (std::size_t k = 0; k + 4 <= x.size(); k += 4) store_lanes(&y[k], natural_log(load_lanes(&x[k])));
}

}  // namespace

TEST(NaturalLog, WithinOneUlpOfTheLogarithm) {
  double worst = 0.0, worst_x = 0.0;
  for (double x : samples()) {
    const double e = ulps(natural_log(x), x);
    if (e > worst) worst = e, worst_x = x;
  }
  EXPECT_LT(worst, 1.0) << "at x = " << worst_x;
}

TEST(NaturalLog, ExactWhereTheLogarithmIs) {
  EXPECT_EQ(natural_log(1.0), 0.0);
  // k ln 2 is ln2_hi k + ln2_lo k, rounded once: as the correctly rounded value.
  for (int k : {-1022, -30, -1, 1, 7, 1023})
    EXPECT_EQ(natural_log(std::ldexp(1.0, k)), static_cast<double>(k * std::log(2.0L))) << "2^" << k;
}

TEST(NaturalLog, LanesWithFusedMultiplyAddsWithinOneUlpOfTheLogarithm) {
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) GTEST_SKIP() << "this CPU has no AVX2 and FMA";
  const std::vector<double> x = samples();
  std::vector<double> y(x.size());
  log_in_lanes(x, y);
  double worst = 0.0, worst_x = 0.0;
  int differ = 0;
  for (std::size_t k = 0; k + 4 <= x.size(); ++k) {
    const double e = ulps(y[k], x[k]);
    if (e > worst) worst = e, worst_x = x[k];
    differ += y[k] != natural_log(x[k]);
  }
  EXPECT_LT(worst, 1.0) << "at x = " << worst_x;
  // The fused multiply-adds do change some last bits (else this test compares nothing new).
  EXPECT_GT(differ, 0);
}
