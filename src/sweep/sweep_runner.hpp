// Runs the runs of a sweep: each in its own directory as a child `rheodem run`
// process (so a run that fails, even by crashing, cannot take the others down),
// `workers` at a time. A run whose summary says it finished is skipped; one with a
// checkpoint is resumed; a chained run waits for the run whose final state it starts
// from. Under mpirun (or srun) each process takes the chains whose group index
// modulo the number of ranks is its rank, so an allocation fills with runs without
// linking MPI. Progress (done / running / failed / pending, ETA from the measured
// throughput) goes to stderr, the state of every run to sweep_status.json, and when
// the runs of this process are over the results table is (re)written from every
// finished run of the sweep.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "sweep/sweep_spec.hpp"

namespace rheodem {

struct SweepOptions {
  std::string executable;  // the rheodem binary to run (default: this process's)
  int verbosity = 1;
  int rank = -1, ranks = -1;  // -1: from the environment (OMPI_/PMI_/SLURM_ variables)
};

enum class RunState { pending, waiting, running, done, failed, skipped, refused };

// A run's directory, and the overrides that make its configuration from the base (its
// grid values, its directory, and for a chained run the checkpoint it starts from).
std::string run_directory(const SweepSpec& spec, const SweepRun& r);
std::vector<std::string> run_overrides(const SweepSpec& spec, const std::vector<SweepRun>& runs, const SweepRun& r);

// What a run directory holds for the run configured by `c`: nothing; the leftovers of a
// failed or unfinished run without a checkpoint; a resumable run; a finished one; or the
// results of another configuration (another trajectory signature), never to be reused.
enum class DirectoryState { empty, leftovers, resumable, finished, other };
DirectoryState directory_state(const std::string& dir, const Config& c);

// A trajectory signature with its initial state's path cut to its last two components (a
// chained run's "uniaxial_run/checkpoint.bin"): what directory_state compares, so that
// finished chained runs committed from one checkout count as finished in another.
std::string portable_signature(const std::string& signature);

// True if a run's summary says it completed `requested_strain` or ended at its box limit.
bool summary_finished(const nlohmann::json& summary, double requested_strain);

// In a run started by a sweep (RHEODEM_SWEEP_PID names it): the run gets SIGTERM (so it
// checkpoints and stops) when the sweep dies, however it dies; a run whose sweep has
// already gone exits at once. Elsewhere it does nothing.
void end_with_parent_sweep();

// Returns 0 when every run of this process finished, 1 if some failed, 130 if interrupted.
int run_sweep(const SweepSpec& spec, const SweepOptions& options);

}  // namespace rheodem
