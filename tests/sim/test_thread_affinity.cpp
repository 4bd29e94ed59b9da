// Thread pinning (run.pin_threads): the decision of pin_plan in every case, and the
// pinning itself, which must put the calling thread on one CPU and give it back its
// former CPUs afterwards.
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>

#include <stdexcept>

#include "sim/thread_affinity.hpp"

using namespace rheodem;

TEST(ThreadAffinity, AutoPinsOnlyARunThatUsesEveryCpu) {
  std::string why;
  EXPECT_EQ(pin_plan(PinMode::automatic, 2, {0, 1}, false, why), (std::vector<int>{0, 1}));
  EXPECT_EQ(why, "pinned to CPUs 0,1");
  EXPECT_TRUE(pin_plan(PinMode::automatic, 1, {0, 1}, false, why).empty());  // room for another run
  EXPECT_NE(why.find("1 of 2 CPUs"), std::string::npos) << why;
  // The CPUs the process may use, in their own numbering (e.g. under taskset).
  EXPECT_EQ(pin_plan(PinMode::automatic, 3, {2, 5, 7}, false, why), (std::vector<int>{2, 5, 7}));
}

TEST(ThreadAffinity, YesPinsWheneverThereAreEnoughCpusNoNever) {
  std::string why;
  EXPECT_EQ(pin_plan(PinMode::yes, 1, {4, 6}, false, why), (std::vector<int>{4}));
  EXPECT_EQ(why, "pinned to CPU 4");
  EXPECT_TRUE(pin_plan(PinMode::yes, 3, {0, 1}, false, why).empty());  // oversubscribed
  EXPECT_NE(why.find("3 threads on 2 CPUs"), std::string::npos) << why;
  EXPECT_TRUE(pin_plan(PinMode::no, 2, {0, 1}, false, why).empty());
}

TEST(ThreadAffinity, TheOpenMpEnvironmentsBindingWins) {
  std::string why;
  EXPECT_TRUE(pin_plan(PinMode::yes, 2, {0, 1}, true, why).empty());
  EXPECT_NE(why.find("OMP_PROC_BIND"), std::string::npos) << why;
}

TEST(ThreadAffinity, ModesParseAndAnUnknownOneIsRefused) {
  EXPECT_EQ(parse_pin_mode("auto"), PinMode::automatic);
  EXPECT_EQ(parse_pin_mode("yes"), PinMode::yes);
  EXPECT_EQ(parse_pin_mode("no"), PinMode::no);
  EXPECT_THROW(parse_pin_mode("always"), std::invalid_argument);
}

namespace {
int cpu_count_of_this_thread() {
  cpu_set_t set;
  CPU_ZERO(&set);
  pthread_getaffinity_np(pthread_self(), sizeof set, &set);
  return CPU_COUNT(&set);
}
}  // namespace

TEST(ThreadAffinity, PinningPutsTheThreadOnOneCpuAndIsUndoneAfterwards) {
  if (std::getenv("OMP_PROC_BIND") || std::getenv("OMP_PLACES") || std::getenv("GOMP_CPU_AFFINITY"))
    GTEST_SKIP() << "the OpenMP environment binds threads itself";
  const int before = cpu_count_of_this_thread();
  {
    const ThreadPinning pin(PinMode::yes, 1);
    ASSERT_TRUE(pin.pinned()) << pin.description();
    EXPECT_EQ(cpu_count_of_this_thread(), 1);
  }
  EXPECT_EQ(cpu_count_of_this_thread(), before);
}
