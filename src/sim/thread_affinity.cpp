#include "sim/thread_affinity.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstdlib>
#include <stdexcept>

#include <omp.h>

namespace rheodem {

PinMode parse_pin_mode(const std::string& value) {
  if (value == "auto") return PinMode::automatic;
  if (value == "yes") return PinMode::yes;
  if (value == "no") return PinMode::no;
  throw std::invalid_argument("run.pin_threads must be \"auto\", \"yes\" or \"no\", not \"" + value + "\"");
}

std::vector<int> pin_plan(PinMode mode, int threads, const std::vector<int>& allowed_cpus,
                          bool environment_binds, std::string& why) {
  const int cpus = int(allowed_cpus.size());
  if (mode == PinMode::no) {
    why = "not pinned (run.pin_threads = \"no\")";
    return {};
  }
  if (environment_binds) {
    why = "bound by the OpenMP environment (OMP_PROC_BIND / OMP_PLACES / GOMP_CPU_AFFINITY)";
    return {};
  }
  if (threads > cpus) {
    why = "not pinned (" + std::to_string(threads) + " threads on " + std::to_string(cpus) + " CPUs)";
    return {};
  }
  if (mode == PinMode::automatic && threads != cpus) {
    why = "not pinned (" + std::to_string(threads) + " of " + std::to_string(cpus) +
          " CPUs; run.pin_threads = \"yes\" pins anyway)";
    return {};
  }
  std::vector<int> plan(allowed_cpus.begin(), allowed_cpus.begin() + threads);
  why = threads > 1 ? "pinned to CPUs " : "pinned to CPU ";
  for (int t = 0; t < threads; ++t) {
    if (t) why.push_back(',');
    why.append(std::to_string(plan[t]));
  }
  return plan;
}

namespace {
std::vector<int> cpus_of(const cpu_set_t& set) {
  std::vector<int> out;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) out.push_back(c);
  return out;
}

bool set_affinity(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) CPU_SET(c, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

bool environment_binds() {
  for (const char* v : {"OMP_PROC_BIND", "OMP_PLACES", "GOMP_CPU_AFFINITY"})
    if (std::getenv(v)) return true;
  return false;
}
}  // namespace

ThreadPinning::ThreadPinning(PinMode mode, int threads) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) {
    description_ = "not pinned (the process's CPUs could not be read)";
    return;
  }
  std::vector<int> plan = pin_plan(mode, threads, cpus_of(set), environment_binds(), description_);
  if (plan.empty()) return;
  previous_.assign(threads, {});
  bool ok = true;
#pragma omp parallel num_threads(threads) reduction(&& : ok)
  {
    const int t = omp_get_thread_num();
    cpu_set_t mine;
    CPU_ZERO(&mine);
    pthread_getaffinity_np(pthread_self(), sizeof mine, &mine);
    previous_[t] = cpus_of(mine);
    ok = set_affinity({plan[t]});
  }
  if (!ok) {  // leave every thread as it was
    restore();
    description_ = "not pinned (the operating system refused)";
    return;
  }
  cpus_ = std::move(plan);
}

void ThreadPinning::restore() const {
#pragma omp parallel num_threads(int(previous_.size()))
  {
    const int t = omp_get_thread_num();
    if (!previous_[t].empty()) set_affinity(previous_[t]);
  }
}

ThreadPinning::~ThreadPinning() {
  if (!cpus_.empty()) restore();
}

}  // namespace rheodem
