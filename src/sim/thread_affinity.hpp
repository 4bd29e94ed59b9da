// Pinning the run's OpenMP threads to CPUs (run.pin_threads).
//
// Unpinned, the operating system may move the threads of a time step between CPUs and
// put two of them on one CPU for a while; every parallel loop then waits for the slower
// thread at its barrier (measured on the benchmark VM: bench/LOG.md, "This round").
// "auto" pins only when the run's threads are as many as the CPUs the process may use,
// so that runs sharing a machine (a sweep's
// workers, or two runs started by hand) are never piled onto the same CPUs; "yes" pins
// whenever there are at least as many CPUs as threads; "no" never pins. Nothing is done
// when the user has already asked OpenMP to bind its threads (OMP_PROC_BIND, OMP_PLACES
// or GOMP_CPU_AFFINITY set), so the environment's binding always wins.
#pragma once

#include <string>
#include <vector>

namespace rheodem {

enum class PinMode { automatic, yes, no };

PinMode parse_pin_mode(const std::string& value);  // "auto", "yes" or "no"

// Which CPUs the threads should go to: thread t to cpus[t]; empty for "do not pin",
// with the reason in `why`. Pure: the decision from the mode, the thread count, the
// CPUs the process may use and whether the environment binds threads itself.
std::vector<int> pin_plan(PinMode mode, int threads, const std::vector<int>& allowed_cpus,
                          bool environment_binds, std::string& why);

// Pins the OpenMP threads of the next parallel regions as planned for this process and
// restores the previous affinity of every thread when destroyed.
class ThreadPinning {
 public:
  ThreadPinning(PinMode mode, int threads);
  ~ThreadPinning();
  ThreadPinning(const ThreadPinning&) = delete;
  ThreadPinning& operator=(const ThreadPinning&) = delete;

  bool pinned() const { return !cpus_.empty(); }
  // "pinned to CPUs 0,1" or why the threads were left to the operating system.
  const std::string& description() const { return description_; }

 private:
  void restore() const;  // every thread back to its CPU set before pinning

  std::vector<int> cpus_;
  std::vector<std::vector<int>> previous_;  // each thread's CPU set before pinning
  std::string description_;
};

}  // namespace rheodem
