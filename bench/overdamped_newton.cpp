// The exact implicit springs' Newton iterations on a run of a configuration: per block of
// steps, the touching and sliding pairs, the Newton iterations (linear solves) of each
// step's last sub-step (mean and largest), the linear solves of the whole step (every
// sub-step and every attempt), the Krylov iterations per step and the wall time per step; with -v, each step's residual
// history (relative to |F_E| + |F_c|), which shows the order of convergence.
// Usage: rheodem_overdamped_newton CONFIG STEPS [BLOCK=10] [-v] [--set section.key=value ...]
// (system.initial_state = a checkpoint: the steps continue that run's state).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "config/derived.hpp"
#include "io/checkpoint.hpp"
#include "sim/runner.hpp"
#include "sim/simulation.hpp"

using namespace rheodem;
using Clock = std::chrono::steady_clock;

namespace {
void count_contacts(const Simulation& sim, int& touching, int& sliding) {
  touching = sliding = 0;
  const Particles& p = sim.particles();
  const PairList& list = sim.neighbours().pairs();
  const ContactParams& cp = sim.settings().interactions.contact;
  for (int i = 0; i < int(p.size()); ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const int j = list.partner[q];
      const Vec3 r = p.position[i] - (p.position[j] + sim.box().shift(list.image[q]));
      const double delta = p.radius[i] + p.radius[j] - norm(r);
      if (!(delta > 0.0)) continue;
      ++touching;
      if (cp.mu > 0.0 && contact_at_coulomb_limit(sim.history().spring[q], delta, cp)) ++sliding;
    }
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s CONFIG STEPS [BLOCK=10] [-v] [--set section.key=value ...]\n", argv[0]);
    return 2;
  }
  const long steps = std::atol(argv[2]);
  long block = 10;
  bool verbose = false;
  std::vector<std::string> sets;
  for (int a = 3; a < argc; ++a) {
    if (!std::strcmp(argv[a], "-v")) verbose = true;
    else if (!std::strcmp(argv[a], "--set") && a + 1 < argc) sets.emplace_back(argv[++a]);
    else block = std::atol(argv[a]);
  }
  const Config c = load_config(argv[1], sets);
  const DerivedNumbers d = derive(c);
  if (!d.problems.empty()) {
    for (const auto& m : d.problems) std::fprintf(stderr, "%s\n", m.c_str());
    return 2;
  }
  // system.initial_state may be a run's checkpoint: its state continued in this
  // configuration's flow from strain 0, as `rheodem run` does (the Newton iterations of a
  // developed state, not of a packing; the checkpoint may be another integrator's).
  std::unique_ptr<Simulation> made;
  if (!c.system.initial_state.empty() && is_checkpoint(c.system.initial_state)) {
    made = std::make_unique<Simulation>(Simulation::continue_in_new_flow(
        simulation_settings(c, d.dt), read_checkpoint(c.system.initial_state, "")));
  } else {
    const InitialState init = make_initial_state(c, 0);
    made = std::make_unique<Simulation>(simulation_settings(c, d.dt), init.particles, init.box);
  }
  Simulation& sim = *made;
  std::printf("N %d, phi %.3g, mu %.3g, k_n %.4g, strain per step %.3g\n", c.system.N, c.system.phi,
              c.contacts.mu, sim.settings().interactions.contact.k_n, d.dt * sim.settings().rate);
  std::printf("%8s %8s %8s %8s %8s %8s %8s %10s %10s\n", "strain", "contacts", "sliding", "newton", "max", "solves",
              "krylov", "substeps", "ms/step");
  long newton = 0, solves = 0, krylov = 0, substeps = 0;
  int worst = 0;
  Clock::time_point t = Clock::now();
  for (long k = 1; k <= steps; ++k) {
    try {
      sim.step();
    } catch (const std::exception& e) {
      std::printf("step %ld failed: %s\n  residuals:", k, e.what());
      for (double r : sim.last_newton_residuals()) std::printf(" %.2e", r);
      std::printf("\n");
      return 1;
    }
    newton += sim.last_solve().newton;
    worst = std::max(worst, sim.last_solve().newton);
    solves += sim.last_newton_solves();
    krylov += sim.last_solve().iterations;
    substeps += sim.last_substeps();
    if (verbose) {
      std::printf("  step %ld:", k);
      for (double r : sim.last_newton_residuals()) std::printf(" %.2e", r);
      std::printf("\n");
    }
    if (k % block == 0) {
      const double ms = 1e3 * std::chrono::duration<double>(Clock::now() - t).count() / double(block);
      int touching, sliding;
      count_contacts(sim, touching, sliding);
      std::printf("%8.4f %8d %8d %8.2f %8d %8.2f %8.1f %10.2f %10.2f\n", sim.strain(), touching, sliding,
                  double(newton) / double(block), worst, double(solves) / double(block), double(krylov) / double(block),
                  double(substeps) / double(block), ms);
      std::fflush(stdout);
      newton = solves = krylov = substeps = 0;
      worst = 0;
      t = Clock::now();
    }
  }
  return 0;
}
