#include "sweep/sweep_runner.hpp"

#include <algorithm>
#include <fcntl.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "config/config.hpp"
#include "io/output_file.hpp"
#include "io/run_directory.hpp"
#include "io/summary.hpp"
#include "config/derived.hpp"
#include "sim/runner.hpp"
#include "sweep/results_table.hpp"

extern char** environ;

namespace rheodem {

namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr const char* kSweepPid = "RHEODEM_SWEEP_PID";

std::atomic<int> g_signal{0};
void on_signal(int s) { g_signal = s; }

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string duration_text(double s) {
  char buf[64];
  const long t = long(s + 0.5);
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t % 3600) / 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

int env_int(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return -1;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return (end && *end == '\0' && x >= 0) ? int(x) : -1;
}

// Rank and size of this process among the sweep's processes (0 and 1 when not launched
// by an MPI or Slurm launcher).
std::pair<int, int> rank_and_size() {
  const char* pairs[][2] = {{"OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"},
                            {"PMI_RANK", "PMI_SIZE"},
                            {"SLURM_PROCID", "SLURM_NTASKS"}};
  for (const auto& p : pairs) {
    const int r = env_int(p[0]), n = env_int(p[1]);
    if (r >= 0 && n > 0 && r < n) return {r, n};
  }
  return {0, 1};
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("rheodem") : p.string();
}

std::string tail_of(const std::string& path, std::size_t max_chars) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > max_chars) s = "..." + s.substr(s.size() - max_chars);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

const char* state_name(RunState s) {
  switch (s) {
    case RunState::pending: return "pending";
    case RunState::waiting: return "waiting";
    case RunState::running: return "running";
    case RunState::done: return "done";
    case RunState::failed: return "failed";
    case RunState::skipped: return "skipped (finished earlier)";
    case RunState::refused: return "refused";
  }
  return "?";
}

struct Job {
  SweepRun run;
  std::vector<std::string> overrides;  // the grid's, its directory and the state it starts from
  Config config;                       // resolved from them
  std::string dir;
  bool mine = false;
  RunState state = RunState::pending;
  double cost = 0.0;  // particle-steps of the whole run
  // What earlier sessions did (a finished or resumable directory's summary): particle-steps
  // and wall seconds.
  double done_before = 0.0, wall_before = 0.0;
  double strain = 0.0;
  pid_t pid = -1;
  double started = 0.0, wall = 0.0;
  int exit_code = 0;
  std::string message;
};

void write_status(const std::string& path, const SweepSpec& spec, const std::vector<Job>& jobs,
                  int rank, int ranks) {
  json j;
  j["sweep"] = spec.source;
  j["rank"] = rank;
  j["ranks"] = ranks;
  json runs = json::array();
  for (const Job& job : jobs) {
    if (!job.mine) continue;
    json p = json::object();
    for (const auto& [k, v] : job.run.point) p[k] = v;
    json r = {{"name", job.run.name}, {"directory", job.dir}, {"state", state_name(job.state)},
              {"point", p}, {"wall_seconds", job.wall}};
    if (job.state == RunState::refused) r["message"] = job.message;
    if (job.state == RunState::failed) {
      r["exit_code"] = job.exit_code;
      r["message"] = job.message;
    }
    runs.push_back(r);
  }
  j["runs"] = runs;
  replace_file(path, j.dump(1) + "\n");
}
}  // namespace

void end_with_parent_sweep() {
  const char* v = std::getenv(kSweepPid);
  if (!v || !*v) return;
  const long sweep = std::strtol(v, nullptr, 10);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  // The sweep may have died before the line above: then this run is an orphan already.
  if (long(::getppid()) != sweep) {
    std::fprintf(stderr, "rheodem: the sweep (pid %ld) that started this run has ended; not starting\n", sweep);
    std::exit(kExitInterrupted);
  }
}

std::string run_directory(const SweepSpec& spec, const SweepRun& r) {
  return (fs::path(spec.output) / r.name).string();
}

std::vector<std::string> run_overrides(const SweepSpec& spec, const std::vector<SweepRun>& runs, const SweepRun& r) {
  // Every value reaches the run as a TOML literal (paths and grid values are data, never
  // spliced into syntax).
  std::vector<std::string> o = r.overrides;
  o.push_back("output.dir=" + toml_string(run_directory(spec, r)));
  if (r.depends_on >= 0)
    o.push_back("system.initial_state=" +
                toml_string((fs::path(run_directory(spec, runs[r.depends_on])) / "checkpoint.bin").string()));
  return o;
}

std::string portable_signature(const std::string& signature) {
  const std::string key = " state=";
  const auto b = signature.find(key);
  if (b == std::string::npos) return signature;
  const auto e = signature.find(" eta_f=", b);
  if (e == std::string::npos) return signature;
  const fs::path state(signature.substr(b + key.size(), e - b - key.size()));
  const std::string tail = state.empty() ? std::string() : (state.parent_path().filename() / state.filename()).string();
  return signature.substr(0, b + key.size()) + tail + signature.substr(e);
}

bool summary_finished(const json& s, double requested_strain) {
  const std::string stop = s.at("run").at("stop").get<std::string>();
  const double reached = s.at("run").at("final_strain").get<double>();
  const bool at_limit = stop.rfind(kStopAtBoxLimit, 0) == 0;
  // A completed run reached the strain it was asked for (a protocol's whole-step segments
  // may end a fraction of a step short of its nominal total).
  double planned = reached;
  if (s.contains("parameters") && s["parameters"].contains("strain")) planned = s["parameters"]["strain"].get<double>();
  return (stop == "completed" && std::max(reached, planned) >= requested_strain * (1 - 1e-9)) || at_limit;
}

DirectoryState directory_state(const std::string& dir, const Config& c) {
  const fs::path d(dir);
  std::ifstream in(d / "summary.json");
  if (in) {
    try {
      const json s = json::parse(in);
      // The run's identity: the trajectory it follows (summaries of earlier rheodems,
      // without one, are taken as the same run).
      const std::string stored = s.at("run").value("trajectory_signature", std::string());
      if (!stored.empty() && portable_signature(stored) != portable_signature(trajectory_signature(c, derive(c).dt)))
        return DirectoryState::other;
      if (summary_finished(s, c.run.strain)) return DirectoryState::finished;
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception&) {
      // An unreadable summary: fall through to the checkpoint.
    }
  }
  if (fs::exists(d / "checkpoint.bin")) return DirectoryState::resumable;
  return run_results(dir).empty() ? DirectoryState::empty : DirectoryState::leftovers;
}

int run_sweep(const SweepSpec& spec, const SweepOptions& opt) {
  auto [rank, ranks] = rank_and_size();
  if (opt.rank >= 0 && opt.ranks > 0) {
    rank = opt.rank;
    ranks = opt.ranks;
  }
  const std::string exe = opt.executable.empty() ? self_executable() : opt.executable;
  fs::create_directories(spec.output);
  const std::string status_path =
      (fs::path(spec.output) / (ranks > 1 ? "sweep_status.rank" + std::to_string(rank) + ".json"
                                          : std::string("sweep_status.json")))
          .string();

  std::vector<Job> jobs;
  const std::vector<SweepRun> expanded = expand_sweep(spec);
  for (const SweepRun& r : expanded) {
    Job j;
    j.run = r;
    j.dir = run_directory(spec, r);
    j.mine = r.group % ranks == rank;
    j.overrides = run_overrides(spec, expanded, r);
    try {
      j.config = load_config(spec.base, j.overrides);
      const DerivedNumbers d = derive(j.config);
      j.strain = j.config.run.strain;
      j.cost = double(j.config.system.N) * double(d.steps_per_strain) * j.config.run.strain;
      const DirectoryState ds = directory_state(j.dir, j.config);
      if (ds == DirectoryState::finished || ds == DirectoryState::resumable) {
        const RunHistory h = read_run_history((std::filesystem::path(j.dir) / "summary.json").string());
        if (h.found && !h.sessions.empty()) {
          const double steps = double(d.steps_per_strain) * j.config.run.strain;
          j.done_before = double(j.config.system.N) * std::min(double(h.sessions.back().last_step), steps);
          for (const SessionRecord& session : h.sessions) j.wall_before += session.wall_seconds;
        }
      }
      if (ds == DirectoryState::finished) j.state = RunState::skipped;
      if (ds == DirectoryState::other) {
        j.state = RunState::refused;
        j.message = j.dir + " holds a run of another configuration (the base file or the grid changed): "
                    "move it away or delete it to rerun";
      }
    } catch (const ConfigError& e) {
      j.state = RunState::failed;
      j.exit_code = 2;
      for (const auto& m : e.messages()) j.message += (j.message.empty() ? "" : "; ") + m;
    }
    jobs.push_back(std::move(j));
  }
  // The runs' processes learn the sweep's pid, so they stop when it dies (end_with_parent_sweep).
  ::setenv(kSweepPid, std::to_string(long(::getpid())).c_str(), 1);

  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int{}, old_term{};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  auto count = [&](RunState s) {
    int n = 0;
    for (const Job& j : jobs) n += j.mine && j.state == s;
    return n;
  };
  auto progress = [&](const std::string& event) {
    write_status(status_path, spec, jobs, rank, ranks);
    if (opt.verbosity <= 0) return;
    // Per integrator (their steps cost very differently): the throughput of its runs
    // (particle-steps per second of one worker: the sessions of earlier sweeps, from the
    // summaries, and the runs finished here), and what is left of them.
    struct Kind {
      double done = 0.0, wall = 0.0, remaining = 0.0;
    };
    std::map<std::string, Kind> kinds;
    for (const Job& j : jobs) {
      if (!j.mine) continue;
      Kind& k = kinds[j.config.run.integrator];
      if (j.wall_before > 0.0) {
        k.done += j.done_before;
        k.wall += j.wall_before;
      }
      if (j.state == RunState::done && j.wall > 0.0) {
        k.done += j.cost - j.done_before;
        k.wall += j.wall;
      }
    }
    for (const Job& j : jobs) {
      if (!j.mine) continue;
      Kind& k = kinds[j.config.run.integrator];
      if (j.state == RunState::pending || j.state == RunState::waiting || j.state == RunState::running) {
        double left = j.cost - j.done_before;
        if (j.state == RunState::running && k.wall > 0.0) left -= std::min(left, (now() - j.started) * k.done / k.wall);
        k.remaining += std::max(left, 0.0);
      }
    }
    double seconds = 0.0;
    std::string unknown, rates;
    for (const auto& [name, k] : kinds) {
      if (!(k.remaining > 0.0)) continue;
      if (k.wall > 0.0 && k.done > 0.0) {
        const double rate = k.done / k.wall;
        seconds += k.remaining / rate / spec.workers;
        char b[64];
        std::snprintf(b, sizeof b, "%s%s %.3g", rates.empty() ? "" : ", ", name.c_str(), rate);
        rates += b;
      } else {
        unknown += (unknown.empty() ? "" : ", ") + name;
      }
    }
    std::string eta = "ETA after the first finished " + (unknown.empty() ? std::string() : unknown + " ") + "run";
    if (!rates.empty())
      eta = "ETA " + duration_text(seconds) + (unknown.empty() ? "" : " + the " + unknown + " runs (none timed yet)") +
            " at " + rates + " particle-steps/s per worker";
    int mine = 0;
    for (const Job& j : jobs) mine += j.mine;
    std::fprintf(stderr, "sweep: %s | %d done, %d running, %d failed, %d to go of %d%s | %s\n",
                 event.c_str(), count(RunState::done) + count(RunState::skipped), count(RunState::running),
                 count(RunState::failed) + count(RunState::refused), count(RunState::pending) + count(RunState::waiting), mine,
                 ranks > 1 ? (" (rank " + std::to_string(rank) + " of " + std::to_string(ranks) + ")").c_str() : "",
                 eta.c_str());
  };

  auto start = [&](Job& j) {
    if (const long holder = directory_holder(j.dir)) {
      j.state = RunState::refused;
      j.message = j.dir + " is in use by another process (pid " + std::to_string(holder) +
                  "): another sweep or run is working on it";
      progress(j.run.name + " refused (in use)");
      return;
    }
    fs::create_directories(j.dir);
    std::vector<std::string> args = {exe, "run"};
    if (!spec.base.empty()) args.push_back(spec.base);
    for (const auto& o : j.overrides) {
      args.push_back("--set");
      args.push_back(o);
    }
    args.push_back("-j");
    args.push_back(std::to_string(spec.threads_per_run));
    args.push_back("-q");
    // A checkpoint is resumed; what a failed or unfinished run left without one is replaced.
    const DirectoryState ds = directory_state(j.dir, j.config);
    if (ds == DirectoryState::resumable) args.push_back("--resume");
    if (ds == DirectoryState::leftovers) args.push_back("--overwrite");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string log = (fs::path(j.dir) / "log.txt").string();
    {
      std::string line = "# sweep: ";
      for (const auto& a : args) line += a + ' ';
      AppendFile(log, /*truncate=*/false).write(line + '\n');
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = -1;
    const int err = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (err != 0) {
      j.state = RunState::failed;
      j.exit_code = -1;
      j.message = std::string("could not start ") + exe + ": " + std::strerror(err);
      progress(j.run.name + " failed to start");
      return;
    }
    j.pid = pid;
    j.state = RunState::running;
    j.started = now();
    progress("started " + j.run.name);
  };

  bool interrupted = false;
  for (;;) {
    // Start what can start.
    int running = count(RunState::running);
    for (Job& j : jobs) {
      if (interrupted) break;
      if (!j.mine || (j.state != RunState::pending && j.state != RunState::waiting)) continue;
      if (j.run.depends_on >= 0) {
        const Job& dep = jobs[j.run.depends_on];
        if (dep.state == RunState::failed || dep.state == RunState::refused) {
          j.state = RunState::failed;
          j.exit_code = -1;
          j.message = "the run it starts from (" + dep.run.name + ") failed";
          progress(j.run.name + " not started");
          continue;
        }
        if (dep.state != RunState::done && dep.state != RunState::skipped) {
          j.state = RunState::waiting;
          continue;
        }
      }
      if (running >= spec.workers) continue;
      start(j);
      running = count(RunState::running);
    }
    if (count(RunState::running) == 0) break;

    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR && g_signal != 0 && !interrupted) {
        interrupted = true;
        for (Job& j : jobs)
          if (j.state == RunState::running) kill(j.pid, SIGINT);  // children checkpoint and stop
        if (opt.verbosity > 0) std::fprintf(stderr, "sweep: interrupted, waiting for the runs to checkpoint\n");
      }
      if (errno == ECHILD) break;
      continue;
    }
    for (Job& j : jobs) {
      if (j.pid != pid || j.state != RunState::running) continue;
      j.wall = now() - j.started;
      j.pid = -1;
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      j.exit_code = code;
      if (code == 0 && directory_state(j.dir, j.config) == DirectoryState::finished) {
        j.state = RunState::done;
        progress("finished " + j.run.name + " in " + duration_text(j.wall));
      } else if (interrupted && code == 130) {
        j.state = RunState::pending;  // resumable from its checkpoint next time
        progress(j.run.name + " interrupted (checkpointed)");
      } else {
        j.state = RunState::failed;
        j.message = code == 0 ? "exited without finishing" : tail_of((fs::path(j.dir) / "log.txt").string(), 600);
        progress(j.run.name + " FAILED (exit " + std::to_string(code) + ")");
      }
    }
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  write_status(status_path, spec, jobs, rank, ranks);

  std::vector<std::string> dirs;
  std::vector<SweepRun> runs;
  for (const Job& j : jobs) {
    dirs.push_back(j.dir);
    runs.push_back(j.run);
  }
  const ResultsTable table = results_table(spec, runs, dirs);
  write_results_table(table, spec.output);
  if (opt.verbosity > 0) {
    std::fprintf(stderr, "sweep: %zu finished runs in %s/results.csv (ensemble over seeds in ensemble.csv)\n",
                 table.rows.size(), spec.output.c_str());
    for (const Job& j : jobs)
      if (j.mine && j.state == RunState::failed)
        std::fprintf(stderr, "sweep: FAILED %s (exit %d): %s\n", j.run.name.c_str(), j.exit_code, j.message.c_str());
      else if (j.mine && j.state == RunState::refused)
        std::fprintf(stderr, "sweep: REFUSED %s: %s\n", j.run.name.c_str(), j.message.c_str());
  }
  if (interrupted) return 130;
  return count(RunState::failed) + count(RunState::refused) > 0 ? 1 : 0;
}

}  // namespace rheodem
