#include "sim/runner.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include <unistd.h>

#include "config/config_keys.hpp"
#include "init/packing.hpp"
#include "io/checkpoint.hpp"
#include "io/dump.hpp"
#include "io/output_file.hpp"
#include "io/run_directory.hpp"
#include "io/summary.hpp"
#include "io/timeseries.hpp"
#include "sim/initial_cell.hpp"
#include "sim/progress.hpp"
#include "sim/thread_affinity.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace rheodem {

namespace fs = std::filesystem;

namespace {
std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }

// While a run holds its directory, SIGINT, SIGTERM and SIGHUP stop it at the end of the
// step with a checkpoint (or, during the packing, before anything is written).
class SignalScope {
 public:
  SignalScope() {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &sa, &old_[k]);
  }
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;
  ~SignalScope() {
    for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &old_[k], nullptr);
  }

 private:
  static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction old_[3] {};
};

// What `cell` (a description) does at `limit`, the strain where its smallest width falls
// below two neighbour-list ranges (0: it starts thinner).
std::string thinning(const Config& c, const std::string& cell, double limit) {
  std::ostringstream m;
  const double min_width = minimum_cell_width(list_range(c));
  if (limit == 0.0)
    m << cell << " is already thinner than " << min_width << " (2 neighbour-list ranges)";
  else
    m << cell << " gets thinner than " << min_width << " (2 neighbour-list ranges) at strain " << limit
      << ", before run.strain = " << c.run.strain;
  return m.str();
}

// The refusal of a run whose cell thins too far, with what to do about it.
std::string thinning_refusal(const Config& c, const std::string& cell, double limit) {
  return thinning(c, cell, limit) +
         ": shorten run.strain, start from a longer cell (system.box), use more particles, use Kraynik-Reinelt "
         "boundaries (flow.boundaries), or set run.end_at_box_limit = true to end there";
}

// A signal that arrived while the packing ran.
struct PackingInterrupted {
  int signal;
};

std::string hexfloat(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

long steps_for(double strain, double rate, double dt) {
  return long(std::llround(strain / (rate * dt)));
}

std::string protocol_signature(const Config& c) {
  std::ostringstream s;
  for (const auto& seg : c.protocol) {
    s << '[' << seg.flow << ' ' << seg.boundaries << ' ' << hexfloat(seg.rate) << ' ' << hexfloat(seg.strain);
    if (seg.oscillatory)
      s << " osc " << hexfloat(seg.amplitude) << ' ' << hexfloat(seg.frequency) << ' ' << hexfloat(seg.cycles);
    if (seg.flow == "general")
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) s << ' ' << hexfloat(seg.gradient(i, j));
    s << ']';
  }
  return s.str();
}
}  // namespace

std::string trajectory_signature(const Config& c, double dt) {
  std::ostringstream s;
  s << "N=" << c.system.N << " phi=" << hexfloat(c.system.phi)
    << " ratio=" << hexfloat(c.system.radius_ratio) << " a=" << hexfloat(c.system.radius)
    << " rho=" << hexfloat(c.system.density) << " seed=" << c.system.seed
    << " state=" << c.system.initial_state << " eta_f=" << hexfloat(c.fluid.eta_f)
    << " contacts=" << c.contacts.enabled << " k_n=" << hexfloat(c.contacts.k_n)
    << " kt/kn=" << hexfloat(c.contacts.kt_over_kn) << " mu=" << hexfloat(c.contacts.mu)
    << (c.contacts.dashpot_n > 0.0 || c.contacts.dashpot_t > 0.0  // absent before dashpots: old checkpoints resume
            ? " dashpots=" + hexfloat(c.contacts.dashpot_n) + "," + hexfloat(c.contacts.dashpot_t)
            : std::string())
    << " lubrication=" << c.lubrication.enabled << " h_cut=" << hexfloat(c.lubrication.h_cut)
    << " h_min=" << hexfloat(c.lubrication.h_min)
    << optional_law_signature(c)  // (empty for the paper's model: older checkpoints resume)
    << " flow=" << c.flow.type
    << " rate=" << hexfloat(c.flow.rate) << " boundaries=" << c.flow.boundaries << " dt=" << hexfloat(dt)
    << " protocol=" << protocol_signature(c)
    << " box=" << c.system.box;
  for (int k = 0; k < 3; ++k) s << ' ' << hexfloat(c.system.box_aspect[k]);
  s << " gradient=";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s << hexfloat(c.flow.gradient(i, j)) << ' ';
  s
    << " skin=" << hexfloat(c.neighbours.skin) << " init_tol=" << hexfloat(c.init.overlap_tolerance)
    << " init_iter=" << c.init.max_iterations;
  // Written only for the inertialess integrator, so velocity-Verlet runs of earlier builds
  // keep their signature (and can be resumed).
  if (c.run.integrator != "verlet")
    s << " integrator=" << c.run.integrator << " scheme=" << c.overdamped.scheme
      << " springs=" << c.overdamped.springs << " solver=" << c.overdamped.solver
      << " tol=" << hexfloat(c.overdamped.tolerance) << " max_disp=" << hexfloat(c.overdamped.max_displacement)
      << (friction_sub_steps_act(c) ? " friction_step=" + hexfloat(c.overdamped.friction_strain_step) : std::string());
  // Likewise only for stress-controlled runs (their steps follow overdamped.strain_step).
  if (c.flow.control != "rate")
    s << " control=" << c.flow.control
      << " target=" << hexfloat(c.flow.control == "stress" ? c.flow.stress : c.flow.pressure)
      << " strain_step=" << hexfloat(c.overdamped.strain_step);
  return s.str();
}

namespace {
// A state given as system.initial_state must be the system the configuration describes:
// its number of particles, volume fraction, smaller radius and radius ratio, so that the
// summary's parameters are true of the run.
void check_state_matches(const Particles& p, double volume, const Config& c) {
  const std::string& path = c.system.initial_state;
  std::vector<std::string> problems;
  std::ostringstream m;
  m.precision(17);
  if (int(p.size()) != c.system.N)
    problems.push_back(path + ": holds " + std::to_string(p.size()) + " particles but system.N = " +
                       std::to_string(c.system.N));
  if (p.size() > 0) {
    const double phi = solid_volume(p) / volume;
    if (!(std::abs(phi - c.system.phi) <= 1e-9 * c.system.phi)) {
      m << path << ": volume fraction " << phi << " differs from system.phi = " << c.system.phi;
      problems.push_back(m.str());
      m.str("");
    }
    const auto [lo, hi] = std::minmax_element(p.radius.begin(), p.radius.end());
    if (!(std::abs(*lo - c.system.radius) <= 1e-9 * c.system.radius)) {
      m << path << ": smallest radius " << *lo << " differs from system.radius = " << c.system.radius;
      problems.push_back(m.str());
      m.str("");
    }
    // A monodisperse state matches radius_ratio = 1 only.
    if (!(std::abs(*hi / *lo - c.system.radius_ratio) <= 1e-9 * c.system.radius_ratio)) {
      m << path << ": radius ratio " << *hi / *lo << " differs from system.radius_ratio = "
        << c.system.radius_ratio;
      problems.push_back(m.str());
      m.str("");
    }
  }
  if (!problems.empty()) throw ConfigError(problems);
}
}  // namespace

namespace {
// The state file read as a dump, its problems (unreadable, or another system) as ConfigError.
DumpFrame read_state_dump(const Config& c) {
  try {
    DumpFrame f = read_dump(c.system.initial_state, c.system.density);
    check_state_matches(f.particles, f.box.volume(), c);
    return f;
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError({std::string("system.initial_state: ") + e.what()});
  }
}
}  // namespace

Box check_initial_state(const Config& c) {
  if (c.system.initial_state.empty()) return Box();
  if (!is_checkpoint(c.system.initial_state)) return read_state_dump(c).box;
  try {
    const SimulationSnapshot prev = read_checkpoint(c.system.initial_state, "");
    check_state_matches(prev.particles, std::abs(determinant(prev.lattice)), c);
    return Box(prev.lattice);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError({std::string("system.initial_state: ") + e.what()});
  }
}

InitialState make_initial_state(const Config& c, int verbosity) {
  InitialState s;
  if (!c.system.initial_state.empty()) {
    DumpFrame f = read_state_dump(c);
    for (auto& v : f.particles.velocity) v = Vec3{};
    for (auto& w : f.particles.angular_velocity) w = Vec3{};
    s.particles = std::move(f.particles);
    s.box = f.box;
    s.origin = c.system.initial_state;
    return s;
  }
  PackingSpec spec;
  spec.n = c.system.N;
  spec.phi = c.system.phi;
  spec.radius = c.system.radius;
  spec.radius_ratio = c.system.radius_ratio;
  spec.density = c.system.density;
  spec.seed = c.system.seed;
  spec.shape = initial_shape(c);
  spec.overlap_tolerance = c.init.overlap_tolerance;
  spec.max_iterations = c.init.max_iterations;
  if (verbosity > 0)
    std::fprintf(stderr, "placing %d spheres at phi = %g (seed %llu) and relaxing overlaps\n",
                 spec.n, spec.phi, (unsigned long long)spec.seed);
  auto progress = [&](int it, double overlap) {
    if (const int sig = g_signal.load()) throw PackingInterrupted{sig};
    if (verbosity > 1 && it % 500 == 0) std::fprintf(stderr, "  relaxation iteration %d: largest overlap %.3g\n", it, overlap);
  };
  PackingResult r = random_packing(spec, progress);
  if (verbosity > 0)
    std::fprintf(stderr,
                 "  relaxed in %d iterations: largest overlap %.3g of the smaller radius%s\n",
                 r.iterations, r.max_overlap,
                 r.converged ? "" : " (tolerance not reached: jammed minimum or iteration limit)");
  s.particles = std::move(r.particles);
  s.box = r.box;
  s.max_overlap = r.max_overlap;
  s.origin = "packing";
  return s;
}

void write_initial_state(const std::string& path, const InitialState& s) {
  const fs::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) fs::create_directories(p.parent_path(), ec);
  if (ec) throw OutputError(p.parent_path().string() + ": cannot create the directory: " + ec.message());
  replace_file(path, dump_frame(0, s.box, s.particles, 17));
}

double memory_estimate_bytes(const Config& c) {
  // Peak resident memory per particle, measured and doubled for margin: velocity-Verlet
  // ~0.93 KB at N = 50,000 (bench/README.md); the inertialess integrator with pcg ~8 KB
  // at N = 8000; with CHOLMOD ~60 KB at N = 8000, its factor's fill growing per particle
  // as N^(1/3) in three dimensions.
  const double n = double(c.system.N);
  double per_particle = 2e3;
  if (c.run.integrator == "overdamped")
    per_particle = c.overdamped.solver == "cholmod" ? 1.2e5 * std::cbrt(std::max(n, 1.0) / 8000.0) : 1.6e4;
  return 64e6 + per_particle * n;
}

DerivedNumbers validate_run(const Config& c, bool resume) {
  DerivedNumbers d = derive(c);
  std::vector<std::string> problems = d.problems;
  const double need = memory_estimate_bytes(c);
  const double have = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (have > 0.0 && need > have) {
    std::ostringstream m;
    m << "system.N = " << c.system.N << " would need about " << need / 1e9 << " GB of memory; this machine has "
      << have / 1e9 << " GB";
    problems.push_back(m.str());
  }
  if (problems.empty() && !resume) try {
    // The starting cell (a state file's, or a fresh packing's) must hold the neighbour list
    // from the start (any flow) and, deforming, until run.strain (or end there when told to).
    const bool from_file = !c.system.initial_state.empty();
    const Box start = from_file ? check_initial_state(c) : initial_packing_box(c);
    const std::string cell = (from_file ? c.system.initial_state + ": its cell (" : std::string("the starting cell (")) +
                             describe_cell(start) + ")";
    double narrowest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) narrowest = std::min(narrowest, start.plane_width(k));
    const double limit = narrowest >= minimum_cell_width(list_range(c)) ? box_limit_from(c, start) : 0.0;
    if (limit == 0.0 && !from_file)
      problems.push_back(thinning(c, cell, 0.0) + ": use more particles (system.N) or a less elongated cell (system.box)");
    else if (limit == 0.0 || (std::isfinite(limit) && !c.run.end_at_box_limit))
      problems.push_back(thinning_refusal(c, cell, limit));
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    // The geometry of extreme but finite inputs (phi = 1e-320: an infinite cell).
    problems.push_back(std::string("the starting cell of system.N = ") + std::to_string(c.system.N) +
                       " spheres at system.phi = " + exact_number(c.system.phi) + " cannot be built: " + e.what());
  }
  if (!problems.empty()) throw ConfigError(problems);
  return d;
}

int run(const Config& c, const RunOptions& opt) {
  if (opt.verbosity > 0) std::fprintf(stderr, "%s", describe(derive(c), c).c_str());
  const DerivedNumbers d = validate_run(c, opt.resume);
#ifdef _OPENMP
  if (c.run.threads > 0) omp_set_num_threads(c.run.threads);
  const int threads = omp_get_max_threads();
#else
  const int threads = 1;
#endif
  const ThreadPinning pinning(parse_pin_mode(c.run.pin_threads), threads);
  if (opt.verbosity > 0) std::fprintf(stderr, "threads: %d, %s\n", threads, pinning.description().c_str());

  const fs::path dir(c.output.dir);
  // A resume without a checkpoint fails before anything (the directory's lock included) is made.
  if (opt.resume && !fs::exists(dir / "checkpoint.bin"))
    throw std::runtime_error((dir / "checkpoint.bin").string() + ": no checkpoint to resume from");
  // Held until the run returns: a second process on this directory is refused.
  const DirectoryLock lock(dir.string());
  g_signal.store(0);
  const SignalScope signals;
  // A new run refuses a directory with results, before anything is written; with
  // --overwrite they are removed once the run is known to start (below).
  if (!opt.resume && !opt.overwrite) {
    const std::vector<std::string> found = run_results(dir.string());
    if (!found.empty()) {
      std::string list;
      for (const auto& f : found) list += (list.empty() ? "" : ", ") + f;
      throw RunDirectoryError(dir.string() + " holds another run's results (" + list +
                              "): continue it with --resume, choose another output.dir, or replace them "
                              "with --overwrite");
    }
  }
  const std::string ckpt = (dir / "checkpoint.bin").string();
  const std::string series = (dir / "timeseries.csv").string();
  const std::string dumpfile = (dir / "trajectory.lammpstrj").string();
  const std::string signature = trajectory_signature(c, d.dt);
  const SimulationSettings settings = simulation_settings(c, d.dt);

  // A cell deformed without remapping thins: refuse (or end) a run before a pair could
  // meet itself through two images.
  const double min_width = minimum_cell_width(list_range(c));
  if (!opt.resume && c.system.initial_state.empty()) {
    const Box start = initial_packing_box(c);  // (its width was checked by validate_run)
    if (opt.verbosity > 0 && settings.flow != FlowKind::shear)
      std::fprintf(stderr, "cell at strain 0: %s (system.box = %s, flow.boundaries = %s)\n",
                   describe_cell(start).c_str(), c.system.box.c_str(), boundaries_name(settings.boundaries));
  }

  std::unique_ptr<Simulation> sim;
  std::vector<std::vector<double>> rows;
  double initial_overlap = 0.0;
  std::string initial_origin;
  long checkpoint_rows = -1;
  RunHistory history;
  if (opt.resume) {
    const SimulationSnapshot snap = read_checkpoint(ckpt, signature, &checkpoint_rows);
    history = read_run_history((dir / "summary.json").string());
    initial_origin = history.found ? history.initial_state : "checkpoint (no earlier summary)";
    initial_overlap = history.initial_overlap;
    sim = std::make_unique<Simulation>(settings, snap);
    if (opt.verbosity > 0)
      std::fprintf(stderr, "resuming %s at step %ld (strain %.6g)\n", ckpt.c_str(), sim->steps(),
                   sim->strain());
  } else if (!c.system.initial_state.empty() && is_checkpoint(c.system.initial_state)) {
    // A new flow from another run's final state (e.g. biaxial after uniaxial).
    const SimulationSnapshot prev = read_checkpoint(c.system.initial_state, "");
    sim = std::make_unique<Simulation>(Simulation::continue_in_new_flow(settings, prev));
    initial_origin = c.system.initial_state;
    if (opt.verbosity > 0)
      std::fprintf(stderr, "continuing the state of %s (%zu contacts) in %s flow from strain 0\n",
                   c.system.initial_state.c_str(), prev.contacts.size(), c.flow.type.c_str());
  } else {
    InitialState init;
    try {
      init = make_initial_state(c, opt.verbosity);
    } catch (const PackingInterrupted& e) {
      std::fprintf(stderr, "rheodem: stopped by signal %d while placing the particles; nothing was saved "
                           "(no step had run): start the run again\n", e.signal);
      return kExitInterrupted;
    }
    initial_overlap = init.max_overlap;
    initial_origin = init.origin;
    try {
      sim = std::make_unique<Simulation>(settings, init.particles, init.box);
    } catch (const SimulationError& e) {
      // The initial state itself fails (overlaps a packing could not relax): a physics
      // failure like any other, with the state saved for a look.
      SimulationSnapshot s;
      s.particles = init.particles;
      s.lattice = s.initial_lattice = s.reference_lattice = init.box.lattice();
      s.reference_positions = init.particles.position;
      remove_run_results(dir.string());
      const std::string fail = (dir / "failure.chk").string();
      write_checkpoint(fail, s, signature);
      std::fprintf(stderr,
                   "rheodem: the initial state (%s) fails before the first step: %s\n"
                   "  (largest overlap %.6g of the smaller radius after the packing; a packing that cannot relax "
                   "needs a lower system.phi or more init.max_iterations)\n  state saved in %s\n",
                   initial_origin.c_str(), e.what(), init.max_overlap, fail.c_str());
      return kExitPhysics;
    }
  }
  // A stress-controlled run's strain per step follows the solved rate: it runs until its
  // strain reaches run.strain (the last step may pass it by less than one step's strain).
  const bool by_strain = sim->controlled();
  double end_strain = c.run.strain;
  long total = by_strain ? std::numeric_limits<long>::max()
               : c.protocol.empty() ? steps_for(c.run.strain, c.flow.rate, d.dt)
                                    : sim->segment_begins().back();
  const double limit = c.protocol.empty()
                           ? box_limit_strain(sim->deformation(), c)
                           : protocol_box_limit(settings.protocol, sim->initial_lattice(), d.dt, min_width);
  std::string stop_at_limit;
  if (std::isfinite(limit)) {
    if (!c.run.end_at_box_limit) throw ConfigError({thinning_refusal(c, "the cell", limit)});
    if (by_strain) end_strain = std::min(end_strain, limit);
    else total = std::min(total, sim->steps_to_strain(limit));
    stop_at_limit = std::string(kStopAtBoxLimit) + ": " + thinning(c, "the cell", limit);
    if (opt.verbosity > 0)
      std::fprintf(stderr, "note: %s; the run ends there\n", thinning(c, "the cell", limit).c_str());
  } else if (opt.verbosity > 0 && (settings.flow != FlowKind::shear || !c.protocol.empty())) {
    std::fprintf(stderr, "cell: stays wider than %g over the whole run\n", min_width);
  }
  // Stress control near the box limit: no step may carry the cell past it (a step's strain is
  // at most about kMaxStepGrowth strain steps).
  const bool limit_ends = by_strain && end_strain < c.run.strain;
  auto more = [&] {
    if (!by_strain) return sim->steps() < total;
    if (limit_ends) return sim->strain() + kMaxStepGrowth * c.overdamped.strain_step <= end_strain;
    return sim->strain() < end_strain;
  };
  // A resumed run that has nothing left to do leaves its files as they are, unless its
  // summary does not say it ended (a session killed before its final summary, or one
  // interrupted at its last step): that summary is completed below, by a session of no step.
  const bool unfinished_summary = history.sessions.empty() || !run_ended(history.sessions.back().stop);
  if (opt.resume && !more() && !unfinished_summary) {
    std::printf("%s: the run is already finished (step %ld, strain %.6g); nothing to do\n", dir.c_str(),
                sim->steps(), sim->strain());
    return kExitOk;
  }
  if (!opt.resume) remove_run_results(dir.string());
  replace_file((dir / "config.toml").string(),
               "# resolved configuration of this run (from " + c.source + ")\n" + to_toml(c));
  const TimeSeriesLayout layout(c);
  std::unique_ptr<TimeSeriesWriter> ts_owner;
  if (opt.resume) {
    std::string torn;
    ts_owner = std::make_unique<TimeSeriesWriter>(series, layout, sim->steps(), checkpoint_rows, &rows, &torn);
    if (!torn.empty()) std::fprintf(stderr, "rheodem: %s\n", torn.c_str());
  } else {
    ts_owner = std::make_unique<TimeSeriesWriter>(series, layout);
  }
  TimeSeriesWriter& ts = *ts_owner;
  AppendFile dump;
  // Rows, frames and checkpoints fall where the strain coordinate crosses multiples of
  // their intervals (whole numbers of steps when the interval is; any rate per segment).
  struct Every {
    double interval = 0.0;
    double next = 0.0;
    // The next multiple of the interval after this strain (a millionth of a step of slack).
    void start(double strain, double per_step) {
      if (interval > 0.0) next = (std::floor((strain + 1e-6 * per_step) / interval) + 1.0) * interval;
    }
    bool due(double strain, double per_step) {
      if (interval <= 0.0 || strain < next - 1e-6 * per_step) return false;
      start(strain, per_step);
      return true;
    }
  };
  Every every_row{c.output.interval}, every_dump{c.output.dump_interval}, every_ckpt{c.output.checkpoint_interval};
  auto per_step = [&] {
    return by_strain ? c.overdamped.strain_step : sim->protocol()[sim->segment()].rate * d.dt;
  };
  for (Every* e : {&every_row, &every_dump, &every_ckpt}) e->start(sim->strain(), per_step());
  const bool dumping = c.output.dump_interval > 0.0;
  if (dumping) {
    if (opt.resume) truncate_dump(dumpfile, sim->steps());
    dump = AppendFile(dumpfile, /*truncate=*/!opt.resume);
  }
  const long first = sim->steps();
  const int n = int(sim->particles().size());

  auto record = [&] {
    const Sample s = sim->measure();
    rows.push_back(layout.row(s));
    ts.write(rows.back());  // straight to the file: current for anyone watching it
    if (opt.verbosity > 1)
      std::fprintf(stderr, "  step %ld strain %.5f eta/eta_f %.6g P %.4g Z %.3f\n", s.step, s.strain,
                   s.flow.viscosity, s.flow.pressure, s.contacts.mean_contacts);
  };
  if (!opt.resume) record();
  // The pair loop keeps what the stress by law needs only at the steps that are rows (a
  // thousandth of a step early: every row's step keeps them, rounding or not), and at a
  // protocol's last step, which is a row too.
  auto keep_stress_parts_for_next_row = [&] {
    sim->keep_stress_parts_from(every_row.interval > 0.0 ? every_row.next - 1e-3 * per_step()
                                                         : std::numeric_limits<double>::infinity());
  };
  keep_stress_parts_for_next_row();
  if (dumping && !opt.resume) dump.write(dump_frame(sim->steps(), sim->box(), sim->particles()));

  Progress progress(opt.verbosity > 0, first, by_strain ? -1 : total, sim->strain());
  const double total_strain = by_strain            ? end_strain
                              : c.protocol.empty() ? double(total) * c.flow.rate * d.dt
                                                   : std::min(c.run.strain, limit);
  const auto wall_start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count(); };
  long solves = 0, iterations = 0, substeps = 0;
  int max_iterations = 0, max_substeps = 0, max_newton = 0;
  long newton = 0;
  double max_residual = 0.0;
  int status = kExitOk;
  std::string stop_reason = "completed";

  // The sessions before this one: one that ended without its final summary (killed)
  // is closed at the checkpoint this session resumes from.
  std::vector<SessionRecord> sessions = history.sessions;
  if (opt.resume && !sessions.empty() && sessions.back().stop == kInProgress) {
    sessions.back().last_step = first;
    sessions.back().stop = "ended without its final summary (killed or crashed); resumed from its checkpoint at step " +
                           std::to_string(first);
  }
  const SessionRecord this_session{utc_now(), rheodem_revision(), first, first, 0.0, threads, kInProgress};
  auto summarise = [&](const std::string& stop) {
    RunRecord rec;
    rec.config = &c;
    rec.derived = &d;
    rec.rows = &rows;
    rec.wall_seconds = elapsed();
    rec.steps_run = sim->steps() - first;
    rec.particles = n;
    rec.threads = threads;
    rec.thread_pinning = pinning.description();
    rec.neighbour_builds = sim->neighbour_builds();
    rec.solves = solves;
    rec.solver_iterations_mean = solves > 0 ? double(iterations) / double(solves) : 0.0;
    rec.solver_iterations_max = max_iterations;
    rec.solver_residual_max = max_residual;
    rec.substeps_mean = solves > 0 ? double(substeps) / double(solves) : 0.0;
    rec.substeps_max = max_substeps;
    rec.newton_solves_mean = solves > 0 ? double(newton) / double(solves) : 0.0;
    rec.newton_solves_max = max_newton;
    rec.initial_overlap = initial_overlap;
    rec.initial_state = initial_origin;
    rec.stop_reason = stop;
    rec.signature = signature;
    rec.sessions = sessions;
    rec.sessions.push_back(this_session);
    rec.sessions.back().last_step = sim->steps();
    rec.sessions.back().wall_seconds = rec.wall_seconds;
    rec.sessions.back().stop = stop;
    rec.final_step = sim->steps();
    rec.final_strain = sim->strain();
    rec.box_limit_strain = limit;
    rec.strain_rate_magnitude = sim->nominal_flow().strain_rate_magnitude();
    rec.lattice = sim->box().lattice();
    write_summary((dir / "summary.json").string(), rec);
    return rec;
  };
  // Every row and frame up to here is made durable before the checkpoint that counts them,
  // so the files on disk always cover what the last checkpoint does.
  long checkpoint_step = opt.resume ? first : -1;
  auto checkpoint = [&](const std::string& path) {
    ts.sync();
    if (dump.is_open()) dump.sync();
    write_checkpoint(path, sim->snapshot(), signature, long(rows.size()));
    if (path == ckpt) checkpoint_step = sim->steps();
  };
  try {
    try {
      while (more()) {
        if (!c.protocol.empty() && sim->steps() + 1 >= total)
          sim->keep_stress_parts_from(-std::numeric_limits<double>::infinity());
        // Each step leaves its last half-kick to the next one (one pass over the particles
        // instead of three) unless the state is looked at in between: every look below, and
        // the end of the loop, finish the step first.
        sim->step(/*defer_last_kick=*/true);
        if (settings.integrator == Integrator::overdamped) {
          const SolveReport& sr = sim->last_solve();
          ++solves;
          iterations += sr.iterations;
          max_iterations = std::max(max_iterations, sr.iterations);
          max_residual = std::max(max_residual, sr.residual);
          substeps += sim->last_substeps();
          max_substeps = std::max(max_substeps, sim->last_substeps());
          newton += sim->last_newton_solves();
          max_newton = std::max(max_newton, sim->last_newton_solves());
        }
        const long step = sim->steps();
        const double strain = sim->strain(), dstrain = per_step();
        if (every_row.due(strain, dstrain)) {
          sim->finish_step();
          record();
          keep_stress_parts_for_next_row();
          progress.update(step, strain, total_strain, rows.back()[layout.column("eta_rel")], n);
        }
        if (every_dump.due(strain, dstrain)) {
          sim->finish_step();
          dump.write(dump_frame(step, sim->box(), sim->particles()));
        }
        if (every_ckpt.due(strain, dstrain)) {
          sim->finish_step();
          checkpoint(ckpt);
          summarise(kInProgress);
        }
        if (const int sig = g_signal.load()) {
          sim->finish_step();
          checkpoint(ckpt);
          std::fprintf(stderr,
                       "rheodem: stopped by signal %d at step %ld (strain %.6g); checkpoint %s\n"
                       "  continue with: rheodem run <config> --resume\n",
                       sig, step, sim->strain(), ckpt.c_str());
          status = kExitInterrupted;
          stop_reason = "interrupted";
          break;
        }
      }
      sim->finish_step();
    } catch (const SimulationError& e) {
      const std::string fail = (dir / "failure.chk").string();
      sim->finish_step();  // (a no-op: a failed step has already done the kick the step before deferred)
      checkpoint(fail);
      std::fprintf(stderr, "rheodem: %s\n  state at the failure saved in %s\n", e.what(), fail.c_str());
      status = kExitPhysics;
      stop_reason = std::string("failed: ") + e.what();
    }
    // A protocol's end need not fall on the row grid: its final state is a row too.
    if (status == kExitOk && !c.protocol.empty() && sim->steps() >= total && !rows.empty() &&
        long(rows.back()[0]) != sim->steps())
      record();
    if (status == kExitOk && !stop_at_limit.empty() && !more()) stop_reason = stop_at_limit;
    if (status == kExitOk) checkpoint(ckpt);
  } catch (const OutputError& e) {
    throw OutputError(std::string(e.what()) + "\n  the run stopped at step " + std::to_string(sim->steps()) +
                      (checkpoint_step >= 0 ? "; --resume continues it from its checkpoint at step " +
                                                  std::to_string(checkpoint_step) + " once its output can be written"
                                            : "; it had written no checkpoint"));
  }
  const double wall = elapsed();
  const RunRecord rec = summarise(stop_reason);
  if (opt.verbosity > 0)
    std::fprintf(stderr, "rheodem: %s after %ld steps in %s (%.3g particle-steps/s on %d threads)\n",
                 stop_reason.c_str(), rec.steps_run, Progress::format_seconds(wall).c_str(),
                 wall > 0 ? double(rec.steps_run) * n / wall : 0.0, threads);
  if (status == kExitOk) {
    if (opt.verbosity > 0 && !stop_at_limit.empty()) std::fprintf(stderr, "rheodem: %s\n", stop_reason.c_str());
    std::printf("results in %s: timeseries.csv, summary.json%s, checkpoint.bin\n", dir.c_str(),
                dumping ? ", trajectory.lammpstrj" : "");
  }
  return status;
}

}  // namespace rheodem
