// in_parallel and parallel_for (core/parallel.hpp): on one thread the body runs outside
// any parallel region (the point: no libgomp team, no futex calls), on several inside
// one; either way every index is visited once and the worksharing constructs inside
// (omp for with a reduction, barrier, critical) give the same results.
#include <gtest/gtest.h>
#include <omp.h>

#include <vector>

#include "core/parallel.hpp"

namespace rheodem {
namespace {

class ThreadCount {  // sets the number of threads for a scope
 public:
  explicit ThreadCount(int n) : saved_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(saved_); }

 private:
  int saved_;
};

TEST(Parallel, OneThreadRunsTheBodyOutsideAnyRegionAndSeveralInsideOne) {
  {
    ThreadCount one(1);
    int calls = 0;
    bool in_region = true;
    in_parallel([&] {
      ++calls;
      in_region = omp_get_level() > 0;  // (omp_in_parallel is false in a team of one)
    });
    EXPECT_EQ(calls, 1);
    EXPECT_FALSE(in_region);
  }
  {
    ThreadCount three(3);
    int calls = 0, team = 0;
    bool in_region = false;
    in_parallel([&] {
#pragma omp critical
      {
        ++calls;
        in_region = omp_get_level() > 0;  // (omp_in_parallel is false in a team of one)
        team = omp_get_num_threads();
      }
    });
    EXPECT_EQ(calls, team);
    EXPECT_TRUE(in_region);
  }
}

TEST(Parallel, EveryIndexOnceAndReductionsAlikeForAnyThreadCount) {
  const int n = 1000;
  for (const int threads : {1, 2, 3, 5}) {
    ThreadCount count(threads);
    std::vector<int> visits(n, 0);
    parallel_for(0, n, [&](int i) { ++visits[i]; });
    for (int i = 0; i < n; ++i) ASSERT_EQ(visits[i], 1) << "index " << i << ", " << threads << " threads";
    std::vector<int> few(10, 0);  // below kSerialBelow: on the calling thread
    parallel_for(0, 10, [&](int i) { few[i] += omp_get_level() > 0 ? 100 : 1; });
    for (int v : few) EXPECT_EQ(v, 1);

    long sum = 0;
    int largest = -1, after_barrier = 0;
    in_parallel([&] {
#pragma omp for schedule(static) reduction(+ : sum) reduction(max : largest)
      for (int i = 0; i < n; ++i) {
        sum += i;
        largest = i > largest ? i : largest;
      }
#pragma omp barrier
#pragma omp critical
      after_barrier += sum == long(n) * (n - 1) / 2 ? 1 : 0;  // every thread sees the whole sum
    });
    EXPECT_EQ(sum, long(n) * (n - 1) / 2) << threads << " threads";
    EXPECT_EQ(largest, n - 1);
    EXPECT_GE(after_barrier, 1);
  }
}

}  // namespace
}  // namespace rheodem
