// Shared fixture of the resume tests: one run of a configuration in a single session
// beside the same run in two, the second resumed from the first's checkpoint.
#pragma once

#include <omp.h>

#include <array>
#include <filesystem>

#include "config/config.hpp"
#include "sim/runner.hpp"

namespace rheodem::fixtures {

// Runs config(dir, strain) to `strain` in one session (base/full) and in two split at
// `split`, the second resumed (base/split), with OpenMP thread counts `threads` for the
// full run, the first session and the resumed one. True if every session exits cleanly.
template <class MakeConfig>
bool run_full_and_resumed(const std::filesystem::path& base, const MakeConfig& config, double split, double strain,
                          std::array<int, 3> threads = {1, 1, 1}) {
  RunOptions quiet;
  quiet.verbosity = 0;
  RunOptions resume = quiet;
  resume.resume = true;
  omp_set_num_threads(threads[0]);
  if (run(config(base / "full", strain), quiet) != kExitOk) return false;
  omp_set_num_threads(threads[1]);
  if (run(config(base / "split", split), quiet) != kExitOk) return false;
  omp_set_num_threads(threads[2]);
  return run(config(base / "split", strain), resume) == kExitOk;
}

}  // namespace rheodem::fixtures
