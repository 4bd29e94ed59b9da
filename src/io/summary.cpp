#include "io/summary.hpp"

#include <cmath>
#include <ctime>
#include <fstream>

#include <nlohmann/json.hpp>
#include <stdexcept>

#include <sys/resource.h>

#include "io/output_file.hpp"
#include "io/timeseries.hpp"
#include "observables/window_average.hpp"

#include "rheodem_revision.hpp"  // RHEODEM_GIT_REVISION (generated in the build tree, cmake/revision.cmake)

namespace rheodem {

std::string rheodem_revision() { return RHEODEM_GIT_REVISION; }

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

RunHistory read_run_history(const std::string& summary_path) {
  RunHistory h;
  std::ifstream in(summary_path);
  if (!in) return h;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    const auto& run = j.at("run");
    h.initial_state = run.value("initial_state", std::string());
    h.initial_overlap = run.value("initial_max_overlap", 0.0);
    if (run.contains("sessions"))
      for (const auto& s : run["sessions"]) {
        SessionRecord r;
        r.started = s.value("started", std::string());
        r.revision = s.value("revision", std::string());
        r.first_step = s.value("first_step", 0L);
        r.last_step = s.value("last_step", 0L);
        r.wall_seconds = s.value("wall_seconds", 0.0);
        r.threads = s.value("threads", 1);
        r.stop = s.value("stop", std::string());
        h.sessions.push_back(r);
      }
    else  // a summary of an earlier rheodem: one session, as it recorded it
      h.sessions.push_back({"", j.value("rheodem_revision", std::string()),
                            run.value("final_step", 0L) - run.value("steps_this_session", 0L),
                            run.value("final_step", 0L), run.value("wall_seconds", 0.0), run.value("threads", 1),
                            run.value("stop", std::string())});
    h.found = true;
  } catch (const std::exception&) {
    // A damaged summary: the history before this session is unknown.
    h = RunHistory{};
  }
  return h;
}

void write_summary(const std::string& path, const RunRecord& r) {
  using nlohmann::json;
  const Config& c = *r.config;
  const DerivedNumbers& d = *r.derived;
  json j;
  j["rheodem_revision"] = RHEODEM_GIT_REVISION;
  j["stress_convention"] =
      "Cauchy: sigma = 2 eta_f E + (1/V)[sum (20pi/3) eta_f a^3 E + sum -(F_h r + r F_h)/2 + sum "
      "-F_c r], r = x1 - x2, F on particle 1; positive viscosity, P = -tr(sigma)/3 > 0 in "
      "compression. Tensor columns are the symmetric part.";
  j["parameters"] = {
      {"N", c.system.N},
      {"phi", c.system.phi},
      {"radius_ratio", c.system.radius_ratio},
      {"a", c.system.radius},
      {"density", c.system.density},
      {"seed", c.system.seed},
      {"eta_f", c.fluid.eta_f},
      {"k_n", c.contacts.k_n},
      {"k_t", c.contacts.kt_over_kn * c.contacts.k_n},
      {"mu", c.contacts.mu},
      {"dashpot_n", c.contacts.dashpot_n},
      {"dashpot_t", c.contacts.dashpot_t},
      {"k_r", c.contacts.kr_over_kn * c.contacts.k_n},
      {"mu_roll", c.contacts.mu_roll},
      {"contacts", c.contacts.enabled},
      {"lubrication", c.lubrication.enabled},
      {"h_cut_over_a", c.lubrication.h_cut},
      {"h_min_over_a", c.lubrication.h_min},
      {"repulsion", c.repulsion.enabled},
      {"flow", c.flow.type},
      {"strain_rate_magnitude", r.strain_rate_magnitude},
      {"box", c.system.box},
      {"rate", c.flow.rate},
      {"strain", c.run.strain},
      {"skin_over_a", c.neighbours.skin},
      {"integrator", c.run.integrator},
  };
  if (c.repulsion.enabled)
    j["parameters"]["repulsion_law"] = {{"F0", c.repulsion.f0},
                                        {"debye_length_over_a", c.repulsion.debye_length},
                                        {"h_cut_over_a", c.repulsion.h_cut}};
  if (c.run.integrator == "overdamped")
    j["parameters"]["overdamped"] = {{"scheme", c.overdamped.scheme},
                                     {"springs", c.overdamped.springs},
                                     {"solver", c.overdamped.solver},
                                     {"tolerance", c.overdamped.tolerance},
                                     {"strain_step", c.overdamped.strain_step},
                                     {"max_displacement", c.overdamped.max_displacement}};
  j["derived"] = {{"stokes", d.stokes},
                  {"rate_hat", d.rate_hat},
                  {"contact_time", d.contact_time},
                  {"damping_time", d.damping_time},
                  {"dt", d.dt},
                  {"contact_time_over_dt", d.contact_steps},
                  {"damping_time_over_dt", d.damping_steps},
                  {"steps_per_strain", d.steps_per_strain},
                  {"viscous_rate", d.viscous_rate},
                  {"relaxation_time", d.relaxation_time}};
  const TimeSeriesLayout layout(c);
  const WindowAverage w = window_average(*r.rows, layout.columns(), layout.column("strain"), c.run.window_start,
                                         c.run.window_end);
  if (c.flow.control != "rate") {
    // The rate is an output: "rate" is its steady mean (the time series' rate column over the
    // window), so rate-based quantities downstream (I_v, the sweep tables) use it.
    const double target = c.flow.control == "stress" ? c.flow.stress : c.flow.pressure;
    j["parameters"]["control"] = {{"kind", c.flow.control}, {"target", target}, {"first_step_rate", c.flow.rate}};
    for (const auto& col : w.columns)
      if (col.name == "rate" && w.rows > 0) j["parameters"]["rate"] = col.mean;
  } else {
    j["parameters"]["control"] = {{"kind", "rate"}};
  }
  json avg = json::object();
  for (const auto& col : w.columns) {
    if (col.name == "step" || col.name == "time") continue;
    avg[col.name] = {{"mean", col.mean},
                     {"stddev", col.stddev},
                     {"sem", col.sem},
                     {"block_rows", col.block},
                     {"sem_converged", col.converged}};
  }
  j["steady"] = {{"window", {w.start, w.end}},
                 {"strain_reached", w.reached},
                 {"window_complete", w.complete},
                 {"rows", w.rows},
                 {"averages", avg}};
  if (!w.complete)
    j["steady"]["warning"] = "the run did not reach the end of the averaging window";
  double wall_total = 0.0, thread_seconds = 0.0;
  long steps_total = 0;
  json sessions = json::array();
  for (const SessionRecord& s : r.sessions) {
    wall_total += s.wall_seconds;
    thread_seconds += s.wall_seconds * s.threads;
    steps_total += s.last_step - s.first_step;
    sessions.push_back({{"started", s.started},
                        {"revision", s.revision},
                        {"first_step", s.first_step},
                        {"last_step", s.last_step},
                        {"wall_seconds", s.wall_seconds},
                        {"threads", s.threads},
                        {"stop", s.stop}});
  }
  j["run"] = {{"stop", r.stop_reason},
              {"final_step", r.final_step},
              {"final_strain", r.final_strain},
              {"initial_state", r.initial_state},
              {"initial_max_overlap", r.initial_overlap},
              {"trajectory_signature", r.signature},
              {"steps_this_session", r.steps_run},
              {"wall_seconds_this_session", r.wall_seconds},
              {"steps", steps_total},
              {"wall_seconds", wall_total},
              {"sessions", sessions},
              {"threads", r.threads},
              {"thread_pinning", r.thread_pinning},
              {"neighbour_builds", r.neighbour_builds},
              {"box_limit_strain", std::isfinite(r.box_limit_strain) ? json(r.box_limit_strain) : json("none")},
              {"final_cell", {{r.lattice(0, 0), r.lattice(0, 1), r.lattice(0, 2)},
                              {r.lattice(1, 0), r.lattice(1, 1), r.lattice(1, 2)},
                              {r.lattice(2, 0), r.lattice(2, 1), r.lattice(2, 2)}}},
              {"particle_steps_per_second",
               wall_total > 0 ? double(steps_total) * r.particles / wall_total : 0.0},
              {"particle_steps_per_second_per_thread",
               thread_seconds > 0 ? double(steps_total) * r.particles / thread_seconds : 0.0}};
  if (c.run.integrator == "overdamped" && r.solves > 0)
    j["run"]["force_balance"] = {{"steps", r.solves},
                                 {"iterations_mean", r.solver_iterations_mean},
                                 {"iterations_max", r.solver_iterations_max},
                                 {"relative_residual_max", r.solver_residual_max},
                                 {"substeps_per_step_mean", r.substeps_mean},
                                 {"substeps_per_step_max", r.substeps_max}};
  if (c.run.integrator == "overdamped" && r.solves > 0 && c.overdamped.springs == "exact") {
    j["run"]["force_balance"]["newton_solves_per_step_mean"] = r.newton_solves_mean;
    j["run"]["force_balance"]["newton_solves_per_step_max"] = r.newton_solves_max;
  }
  // Peak resident memory of the process so far (Linux reports ru_maxrss in KiB).
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0) {
    const double bytes = double(usage.ru_maxrss) * 1024.0;
    j["run"]["peak_rss_bytes"] = bytes;
    j["run"]["peak_rss_bytes_per_particle"] = r.particles > 0 ? bytes / r.particles : 0.0;
  }
  replace_file(path, j.dump(2) + "\n");
}

}  // namespace rheodem
