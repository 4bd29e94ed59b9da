// The run summary (JSON): parameters, derived numbers, steady averages over the
// strain window, and cost (wall time, particle-steps per second), with the history of
// the sessions that made the run (a resumed run adds one; totals are over all of them).
#pragma once

#include <string>
#include <vector>

#include "config/config.hpp"
#include "config/derived.hpp"

namespace rheodem {

// The stop of a session whose summary was written at a checkpoint, before its end.
inline constexpr const char* kInProgress = "in progress";
// How the stops of a run that reached its end begin: "completed", or this (with the reason).
inline constexpr const char* kStopAtBoxLimit = "ended at the box limit";

// True if a stop says the run reached its end (completed, or ended at its box limit).
inline bool run_ended(const std::string& stop) {
  return stop == "completed" || stop.rfind(kStopAtBoxLimit, 0) == 0;
}

// The commit this rheodem was built from.
std::string rheodem_revision();

// One process's share of a run.
struct SessionRecord {
  std::string started;   // UTC, ISO 8601
  std::string revision;  // the rheodem commit
  long first_step = 0, last_step = 0;
  double wall_seconds = 0.0;
  int threads = 1;
  std::string stop;  // why it ended ("in progress" in a summary written at a checkpoint)
};

// What a run's earlier summary says about its history (empty when there is none).
struct RunHistory {
  std::vector<SessionRecord> sessions;
  std::string initial_state;
  double initial_overlap = 0.0;
  bool found = false;
};
RunHistory read_run_history(const std::string& summary_path);

// The current UTC time, ISO 8601.
std::string utc_now();

struct RunRecord {
  const Config* config = nullptr;
  const DerivedNumbers* derived = nullptr;
  const std::vector<std::vector<double>>* rows = nullptr;  // the whole time series
  double wall_seconds = 0.0;
  long steps_run = 0;
  long final_step = 0;
  double final_strain = 0.0;
  int particles = 0;
  int threads = 1;
  std::string thread_pinning;  // sim/thread_affinity.hpp's description
  long neighbour_builds = 0;
  double initial_overlap = 0.0;
  std::string initial_state;
  std::string stop_reason;
  std::string signature;                // the trajectory's (sim/runner.hpp): the run's identity
  std::vector<SessionRecord> sessions;  // every session, this one last
  double box_limit_strain = 0.0;       // strain at which the cell gets too thin (inf: never)
  double strain_rate_magnitude = 0.0;  // abs(E) = sqrt(2 E:E)
  Mat3 lattice;                        // the cell at the end
  // Overdamped: the force balance solved at the end of each step of this session.
  long solves = 0;
  double solver_iterations_mean = 0.0;
  int solver_iterations_max = 0;
  double solver_residual_max = 0.0;
  double substeps_mean = 0.0;  // sub-steps per step (overdamped.max_displacement)
  int substeps_max = 0;
  double newton_solves_mean = 0.0;  // exact springs: linear solves per step (Newton iterations)
  int newton_solves_max = 0;
};

// Replaces the summary atomically; throws OutputError when it cannot be written.
void write_summary(const std::string& path, const RunRecord& r);

}  // namespace rheodem
