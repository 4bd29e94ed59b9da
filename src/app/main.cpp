// rheodem command line: `run`, `init` and `check` subcommands.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <csignal>
#include <new>

#include <cerrno>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "config/config_keys.hpp"
#include "io/output_file.hpp"
#include "io/run_directory.hpp"
#include "config/derived.hpp"
#include "sim/initial_cell.hpp"
#include "sim/simulation.hpp"
#include "sim/runner.hpp"
#include "sweep/results_table.hpp"
#include "sweep/sweep_runner.hpp"
#include "sweep/sweep_spec.hpp"

using namespace rheodem;

namespace {
// Runs a command, turning exceptions into the documented exit codes and messages.
template <class F>
int guarded(F&& command) {
  try {
    return command();
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "rheodem: %s\n", e.what());
    return kExitConfig;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "rheodem: output error: %s\n", e.what());
    return kExitOutput;
  } catch (const RunDirectoryError& e) {
    std::fprintf(stderr, "rheodem: %s\n", e.what());
    return kExitDirectory;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "rheodem: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rheodem: error: %s\n", e.what());
    return 1;
  }
}
}  // namespace

int main(int argc, char** argv) {
  // A file-size limit (ulimit -f) then fails the write, which is reported, instead of
  // killing the process mid-row.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"rheodem: rheology of dense non-Brownian suspensions (lubrication + frictional contacts)"};
  app.require_subcommand(1);

  std::string config_path;
  std::vector<std::string> overrides;
  bool quiet = false, verbose = false, resume = false, overwrite = false;
  int threads = -1;
  std::string state_out;

  auto add_common = [&](CLI::App* sub) {
    sub->add_option("config", config_path, "TOML configuration (omitted: the paper's defaults)");
    sub->add_option("--set", overrides, "override a field: section.key=value (repeatable)");
    sub->add_flag("-q,--quiet", quiet, "no progress output");
    sub->add_flag("-v,--verbose", verbose, "print every time-series row");
  };
  CLI::App* run_cmd = app.add_subcommand("run", "run a simulation");
  add_common(run_cmd);
  run_cmd->add_flag("--resume", resume, "continue from the output directory's checkpoint");
  run_cmd->add_flag("--overwrite", overwrite, "replace the results of an earlier run in the output directory")
      ->excludes("--resume");
  run_cmd->add_option("-j,--threads", threads, "OpenMP threads (same as --set run.threads=N)");
  CLI::App* init_cmd = app.add_subcommand("init", "write a relaxed random initial state");
  add_common(init_cmd);
  init_cmd->add_option("-o,--output", state_out, "state file to write (LAMMPS dump format)")->required();
  CLI::App* check_cmd = app.add_subcommand("check", "validate a configuration and print derived numbers");
  add_common(check_cmd);
  CLI::App* keys_cmd =
      app.add_subcommand("keys", "print every configuration key with its default and meaning (README's table)");

  CLI::App* sweep_cmd = app.add_subcommand("sweep", "run a grid of runs (phi x flow x mu x seed ...) and tabulate them");
  std::string sweep_path;
  int workers = 0;
  bool dry_run = false, table_only = false;
  sweep_cmd->add_option("sweep", sweep_path, "sweep file (TOML with [grid]; see src/sweep/sweep_spec.hpp)")->required();
  sweep_cmd->add_option("-w,--workers", workers, "runs at once (overrides the file's workers)");
  sweep_cmd->add_flag("-n,--dry-run", dry_run, "list the runs, their directories and states; run nothing");
  sweep_cmd->add_flag("--table", table_only, "only rewrite the results table from finished runs");
  sweep_cmd->add_flag("-q,--quiet", quiet, "no progress output");

  // Analysis lives in Python (numpy/scipy/matplotlib): these hand over to it.
  std::string analysis_dir;
  CLI::App* plot_cmd = app.add_subcommand("plot", "figures of a sweep (the paper's panels + report) or of one run");
  plot_cmd->add_option("dir", analysis_dir, "sweep or run directory")->required();
  plot_cmd->footer("Options after DIR are passed on: --window START END, -o OUT");
  plot_cmd->prefix_command();
  CLI::App* fit_cmd = app.add_subcommand("fit", "fit a sweep's results table (viscosity divergence, phi(I'), tau'(I'))");
  fit_cmd->add_option("dir", analysis_dir, "sweep directory")->required();
  fit_cmd->footer("Options after DIR are passed on: --window START END");
  fit_cmd->prefix_command();
  CLI::App* render_cmd = app.add_subcommand("render", "snapshots, animation and contact network of a run's dump");
  render_cmd->add_option("dir", analysis_dir, "run directory (with trajectory.lammpstrj)")->required();
  render_cmd->footer("Options after DIR are passed on: --colour contacts|pressure, --every K, --size PX, --no-movie, -o OUT");
  render_cmd->prefix_command();  // everything after DIR goes to the Python side, in order

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints the message (or the help, code 0)
    return code == 0 ? kExitOk : kExitConfig;
  }
  if (*keys_cmd) {
    std::fputs(markdown_key_table().c_str(), stdout);
    return kExitOk;
  }
  if (*plot_cmd || *fit_cmd || *render_cmd) {
    const std::string script = std::string(RHEODEM_PYTHON_DIR) + "/rheodem/cli.py";
    std::vector<std::string> args = {"/usr/bin/python3", script,
                                     *plot_cmd ? "plot" : (*fit_cmd ? "fit" : "render"), analysis_dir};
    CLI::App* cmd = *plot_cmd ? plot_cmd : (*fit_cmd ? fit_cmd : render_cmd);
    for (const auto& a : cmd->remaining()) args.push_back(a);
    std::vector<char*> argv_py;
    for (auto& a : args) argv_py.push_back(a.data());
    argv_py.push_back(nullptr);
    execv(argv_py[0], argv_py.data());
    std::fprintf(stderr, "rheodem: cannot run %s %s: %s (install python3-matplotlib and python3-scipy)\n",
                 args[0].c_str(), script.c_str(), std::strerror(errno));
    return 1;
  }
  if (*sweep_cmd) {
    return guarded([&]() -> int {
      SweepSpec spec = load_sweep(sweep_path);
      if (workers > 0) spec.workers = workers;
      const std::vector<SweepRun> runs = expand_sweep(spec);
      if (dry_run || table_only) {
        std::vector<std::string> dirs;
        for (const SweepRun& r : runs) dirs.push_back(run_directory(spec, r));
        if (table_only) {
          const ResultsTable t = results_table(spec, runs, dirs);
          write_results_table(t, spec.output);
          std::printf("%zu finished runs tabulated in %s/results.csv\n", t.rows.size(), spec.output.c_str());
          return kExitOk;
        }
        for (const SweepRun& r : runs) {
          const Config c = load_config(spec.base, run_overrides(spec, runs, r));
          const char* state[] = {"new", "new (restarts: an unfinished or failed run left no checkpoint)", "resumable",
                                 "finished", "REFUSED: holds a run of another configuration"};
          std::printf("%-40s %-10s%s\n", r.name.c_str(), state[int(directory_state(dirs[r.index], c))],
                      r.depends_on >= 0 ? (" (starts from " + runs[r.depends_on].name + ")").c_str() : "");
        }
        std::printf("%zu runs in %s, %d at a time with %d threads each\n", runs.size(), spec.output.c_str(),
                    spec.workers, spec.threads_per_run);
        return kExitOk;
      }
      SweepOptions o;
      o.verbosity = quiet ? 0 : 1;
      return run_sweep(spec, o);
    });
  }
  if (threads >= 0) overrides.push_back("run.threads=" + std::to_string(threads));
  const int verbosity = quiet ? 0 : (verbose ? 2 : 1);

  return guarded([&]() -> int {
    const Config c = load_config(config_path, overrides);
    if (*check_cmd) {
      const DerivedNumbers d = derive(c);
      std::printf("%s", describe(d, c).c_str());
      std::printf("  memory (estimate)                         = %.3g GB\n", memory_estimate_bytes(c) / 1e9);
      validate_run(c, false);  // refuses exactly what `run` refuses
      if ((c.flow.type != "shear" || !c.protocol.empty()) && c.system.initial_state.empty()) {
        const double limit = fresh_box_limit(c);
        std::printf("  starting cell: %s; ", describe_cell(initial_packing_box(c)).c_str());
        if (std::isfinite(limit))
          std::printf("it gets thinner than 2 list ranges at strain %.4g (run.strain = %g): the run will end there "
                      "(run.end_at_box_limit)\n", limit, c.run.strain);
        else
          std::printf("it stays wide enough up to run.strain = %g\n", c.run.strain);
      }
      std::printf("configuration is valid\n");
      return kExitOk;
    }
    if (*init_cmd) {
      const InitialState s = make_initial_state(c, verbosity);
      write_initial_state(state_out, s);
      std::printf("initial state (N = %d, phi = %g, largest overlap %.3g of the smaller radius) in %s\n",
                  c.system.N, c.system.phi, s.max_overlap, state_out.c_str());
      return kExitOk;
    }
    end_with_parent_sweep();
    RunOptions o;
    o.resume = resume;
    o.overwrite = overwrite;
    o.verbosity = verbosity;
    return run(c, o);
  });
}
