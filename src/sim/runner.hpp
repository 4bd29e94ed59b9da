// A whole run: initial state, the time loop, and everything written along the way
// (time series, dumps, checkpoints, summary), with progress and clean stops on
// SIGINT/SIGTERM or on a physics failure.
#pragma once

#include <string>

#include "config/config.hpp"
#include "config/derived.hpp"
#include "sim/simulation.hpp"

namespace rheodem {

struct RunOptions {
  bool resume = false;
  bool overwrite = false;  // replace the results of an earlier run in the output directory
  int verbosity = 1;  // 0 quiet, 1 progress, 2 verbose (every output row)
};

// Exit codes of `rheodem run`.
inline constexpr int kExitOk = 0;
inline constexpr int kExitConfig = 2;
inline constexpr int kExitPhysics = 3;
inline constexpr int kExitOutput = 4;     // an output could not be written (io/output_file.hpp)
inline constexpr int kExitDirectory = 5;  // the output directory is busy or holds another run
inline constexpr int kExitInterrupted = 130;

// Parameters that fix the trajectory; a checkpoint only resumes under the same ones.
std::string trajectory_signature(const Config& c, double dt);

// Reads the state named by system.initial_state (a dump or a checkpoint) and throws
// ConfigError unless it holds the configured N, phi, radius and radius ratio (or cannot
// be read); returns its cell. Nothing to check without one (an empty Box).
Box check_initial_state(const Config& c);

// The peak memory a run of this configuration is estimated to need, in bytes.
double memory_estimate_bytes(const Config& c);

// Everything `run` refuses before it starts, in one place, so that `check` refuses
// exactly what `run` does: the derived numbers' problems (config/derived.hpp), more memory
// than the machine has, an initial state that is not the configured system, and a fresh
// packing's cell too thin for the neighbour list at the start or before run.strain.
// Throws ConfigError listing them; returns the derived numbers.
DerivedNumbers validate_run(const Config& c, bool resume);

// Builds (or reads) the initial state described by the configuration.
struct InitialState {
  Particles particles;
  Box box;
  double max_overlap = 0.0;
  std::string origin;  // "packing" or the state file
};
InitialState make_initial_state(const Config& c, int verbosity);

// Writes an initial state (as made by make_initial_state) to a dump file.
void write_initial_state(const std::string& path, const InitialState& s);

int run(const Config& c, const RunOptions& options);

}  // namespace rheodem
