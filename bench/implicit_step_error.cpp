// How far the implicit springs' linear law is from the contact law over one step.
// From a saved state (a run's checkpoint.bin and its config), takes Euler steps at the
// state's rate (rate control, implicit springs, no sub-steps) of dt = factor x
// overdamped.strain_step / rate, and compares, per touching pair, the contact stress the
// force balance was solved for (the state's contact forces plus their linear growth over
// the step, contact_resistance.hpp) with the contact stress the contact law gives after
// the step; pairs that touch before and after (persisting), only after (new) and only
// before (broken) are summed apart. Prints the flow's shear component (xy) of each sum.
// Usage: rheodem_implicit_step_error CONFIG CHECKPOINT [FACTOR=1] [STEPS=5]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "io/checkpoint.hpp"
#include "config/config.hpp"
#include "overdamped/contact_resistance.hpp"
#include "forces/pair_geometry.hpp"
#include "config/derived.hpp"
#include "sim/simulation.hpp"

using namespace rheodem;

namespace {
struct PairStress {
  double solved = 0.0, after = 0.0;
  bool before_step = false, after_step = false;
};
using Pairs = std::map<std::pair<int, int>, PairStress>;

// xy stress -(1/V) (F1 r^T) of every touching pair: before the step with the linear growth
// over dt added (what the balance holds for), after it as the contact law gives it.
void scan(const Simulation& sim, double dt, bool before, Pairs& out) {
  const Particles& p = sim.particles();
  const PairList& list = sim.neighbours().pairs();
  const Box& box = sim.box();
  const ContactParams& cp = sim.settings().interactions.contact;
  for (int i = 0; i < int(p.size()); ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const PairGeometry g = listed_pair_geometry(box, p, list, i, q);
      const int j = g.j;
      const PairKinematics k = pair_kinematics(g, sim.flow(), p);
      const double delta = -g.gap;
      if (!(delta > 0.0)) continue;
      const Vec3 n = g.n;
      Vec3 f = cp.k_n * delta * n - cp.k_t * project_spring(sim.history().spring[q], n);
      PairStress& s = out[{std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])}];
      if (before) {
        f += pair_resistance_force(k, n, implicit_contact_scalars(k.a1, k.a2, delta, sim.history().spring[q], dt, cp),
                                   1.0)
                 .force1;
      }
      const Mat3 m = (-1.0 / box.volume()) * outer(f, k.r);
      (before ? s.solved : s.after) = 0.5 * (m(0, 1) + m(1, 0));
      (before ? s.before_step : s.after_step) = true;
    }
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s CONFIG CHECKPOINT [FACTOR=1] [STEPS=5]\n", argv[0]);
    return 2;
  }
  const Config c = load_config(argv[1], {});
  const SimulationSnapshot snap = read_checkpoint(argv[2], "");
  const double factor = argc > 3 ? std::atof(argv[3]) : 1.0;
  const int steps = argc > 4 ? std::atoi(argv[4]) : 5;
  SimulationSettings s = simulation_settings(c, derive(c).dt);
  const double rate = snap.rate > 0.0 ? snap.rate : s.rate;  // a stress-controlled state keeps its rate
  s.control.control = FlowControl::rate;
  s.rate = rate;
  s.protocol.clear();
  s.dt = factor * c.overdamped.strain_step / rate;
  s.overdamped.scheme = OverdampedScheme::euler;
  s.overdamped.implicit_springs = true;
  s.overdamped.max_displacement = 0.0;
  Simulation sim = Simulation::continue_in_new_flow(s, snap);
  std::printf("dt %.4g (strain %.3g per step), rate %.4g, k_n %.4g, mu %.3g\n", s.dt, s.dt * rate, rate,
              s.interactions.contact.k_n, s.interactions.contact.mu);
  std::printf("%5s %12s %12s %12s %6s %12s %6s %12s\n", "step", "solved", "after", "persisting", "new", "new xy",
              "broken", "broken xy");
  for (int k = 0; k < steps; ++k) {
    Pairs pairs;
    scan(sim, s.dt, true, pairs);
    sim.step();
    scan(sim, s.dt, false, pairs);
    double solved = 0, after = 0, pers_solved = 0, pers_after = 0, fresh = 0, broken = 0;
    int n_new = 0, n_broken = 0;
    for (const auto& [ids, ps] : pairs) {
      solved += ps.solved;
      after += ps.after;
      if (ps.before_step && ps.after_step) {
        pers_solved += ps.solved;
        pers_after += ps.after;
      } else if (ps.after_step) {
        fresh += ps.after;
        ++n_new;
      } else {
        broken += ps.solved;
        ++n_broken;
      }
    }
    std::printf("%5d %12.5g %12.5g %12.5g %6d %12.5g %6d %12.5g\n", k + 1, solved, after, pers_after - pers_solved,
                n_new, fresh, n_broken, broken);
  }
  return 0;
}
