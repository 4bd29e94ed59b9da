// Stress-controlled runs of the inertialess integrator (overdamped/stress_control.hpp):
// the measured stress equals the target at every step (explicit springs, where the held
// and the measured stress are the same; with and without contact dashpots), the held stress does with implicit springs, the
// dilute limit gives the Einstein rate, holding a rate-controlled state's stress gives
// back its rate, the time step follows the rate, and restarts (in memory and through the
// runner's checkpoint) are bit-identical.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/checkpoint.hpp"
#include "config/config.hpp"
#include "config/derived.hpp"
#include "sim/runner.hpp"
#include "resume_support.hpp"
#include "test_support.hpp"

using namespace rheodem;
using namespace rheodem::fixtures;
namespace fs = std::filesystem;

namespace {
SimulationSettings overdamped(FlowKind k, double rate, double dt, OverdampedScheme scheme, bool implicit_springs) {
  SimulationSettings s = model_settings(k, rate, dt);
  s.integrator = Integrator::overdamped;
  s.overdamped.scheme = scheme;
  s.overdamped.tolerance = 1e-10;
  s.overdamped.implicit_springs = implicit_springs;
  if (!implicit_springs) s.max_dt = dt;  // explicit springs: the step stays within their bound
  return s;
}

SimulationSettings controlled(SimulationSettings s, FlowControl control, double target, double strain_step) {
  s.control.control = control;
  s.control.value = target;
  s.control.flow = s.flow;
  s.control.unit_strain_rate = symmetric_part(s.gradient);
  s.strain_step = strain_step;
  return s;
}

double scalar_of(const SimulationSettings& s, const Sample& m) {
  return controlled_scalar(s.control, m.stress.total());
}
}  // namespace

TEST(StressControl, MeasuredStressEqualsTheTargetEveryStepWithExplicitSprings) {
  // Explicit springs: the stress the rate is solved for is the stress the pair loop measures
  // after the solve, so the two agree to rounding (1e-12 of the target) at every step, for
  // the scalar stress of shear and uniaxial extension and for the pressure.
  const PackingResult init = packing(150, 0.52, 11);
  struct Case {
    FlowKind flow;
    FlowControl control;
    double target;
  };
  for (const Case& c : {Case{FlowKind::shear, FlowControl::stress, 0.05}, Case{FlowKind::uniaxial, FlowControl::stress, 0.1},
                        Case{FlowKind::shear, FlowControl::pressure, 0.03}})
    for (OverdampedScheme scheme : {OverdampedScheme::euler, OverdampedScheme::midpoint})
      for (bool dashpots : {false, true}) {
      // dt well inside the explicit springs' bound (6 pi eta_f a / k_n = 4.7e-4 here).
      SimulationSettings s = controlled(overdamped(c.flow, 0.05, 2e-4, scheme, false), c.control, c.target, 1e-5);
      // Dashpots comparable to the drag (6 pi eta_f a = 0.94): in the matrix, in the stress
      // the rate is solved for, and in the pair loop's measured stress alike.
      if (dashpots) s.interactions.contact.gamma_n = 2.0, s.interactions.contact.gamma_t = 0.7;
      Simulation sim(s, init.particles, init.box);
      EXPECT_NEAR(scalar_of(s, sim.measure()) / c.target, 1.0, 1e-12);
      double strain = 0.0;
      for (int k = 0; k < 40; ++k) {
        sim.step();
        ASSERT_NEAR(scalar_of(s, sim.measure()) / c.target, 1.0, 1e-12)
            << flow_name(c.flow) << " " << flow_control_name(c.control) << " step " << k << " dashpots " << dashpots;
        ASSERT_GT(sim.strain(), strain);
        strain = sim.strain();
      }
      EXPECT_GT(sim.measure().contacts.mean_contacts, 0.5);  // contacts carry part of it
    }
}

TEST(StressControl, HeldStressEqualsTheTargetWithImplicitSprings) {
  // Implicit springs: the rate holds the stress with the contact forces at the step's end
  // (the forces the balance holds for). Rebuilt here from the state after each step (the
  // measured stress plus the springs' growth over the next solve's implicit step, h for
  // Euler and h/2 for the midpoint's predictor) it equals the target; the measured stress
  // (contact forces at the step's start) follows it within the growth over a step.
  const PackingResult init = packing(150, 0.55, 12);
  for (OverdampedScheme scheme : {OverdampedScheme::euler, OverdampedScheme::midpoint}) {
    SimulationSettings s = controlled(overdamped(FlowKind::shear, 0.05, 0.02, scheme, true), FlowControl::stress,
                                      0.1, 1e-3);
    Simulation sim(s, init.particles, init.box);
    double t = sim.time(), growth_max = 0.0;
    for (int k = 0; k < 60; ++k) {
      sim.step();
      const double h = sim.time() - t;
      t = sim.time();
      const ImplicitContacts next{scheme == OverdampedScheme::euler ? h : 0.5 * h, s.interactions.contact,
                                  &sim.history()};
      const Mat3 growth = linear_pair_stress(sim.box(), sim.flow(), sim.particles(), sim.neighbours().pairs(), false,
                                             s.interactions.lub, next);
      const double held = controlled_scalar(s.control, sim.measure().stress.total() + growth);
      ASSERT_NEAR(held / 0.1, 1.0, 1e-9) << k;
      ASSERT_NEAR(sim.controlled_value() / 0.1, 1.0, 1e-12) << k;
      growth_max = std::max(growth_max, std::abs(controlled_scalar(s.control, growth)));
    }
    EXPECT_GT(growth_max, 1e-4);  // the springs' growth is part of it
    EXPECT_NEAR(scalar_of(s, sim.measure()) / 0.1, 1.0, 0.1);
    EXPECT_GT(sim.measure().contacts.mean_contacts, 1.0);
  }
}

TEST(StressControl, DiluteSuspensionFlowsAtTheEinsteinRate) {
  // Without pair forces the stress is the fluid's and the Einstein stresslets',
  // (1 + 5 phi / 2) eta_f times the flow's Newtonian scalar (eta_f g for shear, 3 eta_f g
  // for uniaxial extension): the solved rate is the target over that, at every step.
  const double phi = 0.2;
  const PackingResult init = packing(200, phi, 5);
  for (FlowKind kind : {FlowKind::shear, FlowKind::uniaxial})
    for (OverdampedScheme scheme : {OverdampedScheme::euler, OverdampedScheme::midpoint}) {
      SimulationSettings s = controlled(overdamped(kind, 0.2, 0.02, scheme, true), FlowControl::stress, 0.3, 1e-2);
      s.interactions.lubrication = false;
      s.interactions.contacts = false;
      Simulation sim(s, init.particles, init.box);
      const double expected = 0.3 / (s.interactions.eta_f * (1.0 + 2.5 * phi) * newtonian_trouton(kind));
      for (int k = 0; k < 5; ++k) {
        sim.step();
        EXPECT_NEAR(sim.controlled_rate() / expected, 1.0, 1e-12) << flow_name(kind);
      }
      EXPECT_NEAR(sim.measure().rate / expected, 1.0, 1e-12);
      EXPECT_NEAR(sim.measure().flow.viscosity / (1.0 + 2.5 * phi) / newtonian_trouton(kind), 1.0, 1e-10);
      // Every step takes the strain step (the guessed rate's dt, 0.02, is longer than
      // strain_step / rate here, so the growth limit does not act).
      EXPECT_NEAR(sim.strain(), 5 * 1e-2, 1e-12);
      EXPECT_NEAR(sim.time(), 5 * 1e-2 / expected, 1e-12);
    }
}

TEST(StressControl, PressureOfAFlowWithoutPairsCannotBeHeld) {
  // Without pair forces no rate makes a pressure: the run stops with a located error.
  const PackingResult init = packing(100, 0.2, 5);
  SimulationSettings s = controlled(overdamped(FlowKind::shear, 0.2, 0.02, OverdampedScheme::euler, true),
                                    FlowControl::pressure, 0.3, 1e-2);
  s.interactions.lubrication = false;
  s.interactions.contacts = false;
  EXPECT_THROW(Simulation(s, init.particles, init.box), SimulationError);
}

TEST(StressControl, HoldingTheStressOfARateControlledStateGivesBackItsRate) {
  // The rate enters the balance linearly, so the split is exact: a state sheared at rate g
  // and its stress s, held from the same state, is solved at rate g (to the solver's tolerance).
  const PackingResult init = packing(150, 0.55, 13);
  for (FlowKind kind : {FlowKind::shear, FlowKind::planar, FlowKind::biaxial}) {
    const double g = 0.05;
    SimulationSettings rate_run = overdamped(kind, g, 2e-4, OverdampedScheme::euler, false);
    Simulation warm(rate_run, init.particles, init.box);
    for (int k = 0; k < 30; ++k) warm.step();
    const SimulationSnapshot state = warm.snapshot();
    Simulation again = Simulation::continue_in_new_flow(rate_run, state);
    const double target = controlled_scalar(controlled(rate_run, FlowControl::stress, 1.0, 1e-5).control,
                                            again.measure().stress.total());
    SimulationSettings stress_run = controlled(rate_run, FlowControl::stress, target, 1e-5);
    stress_run.rate = 3.0 * g;  // the guess does not matter
    Simulation held = Simulation::continue_in_new_flow(stress_run, state);
    EXPECT_NEAR(held.controlled_rate() / g, 1.0, 1e-7) << flow_name(kind);
    EXPECT_GT(held.measure().contacts.mean_contacts, 0.3);  // the contact part of the split is there
  }
}

TEST(StressControl, TimeStepFollowsTheRateAndGrowsAtMostByTheLimit) {
  // dt = strain_step / g, at most 1.25 x the last dt: from a guessed rate 100 times too
  // fast the step grows geometrically, then each step takes the strain step.
  const PackingResult init = packing(100, 0.2, 6);
  SimulationSettings s = controlled(overdamped(FlowKind::shear, 20.0, 1e-3 / 20.0, OverdampedScheme::midpoint, true),
                                    FlowControl::stress, 0.06, 1e-3);
  s.interactions.lubrication = false;
  s.interactions.contacts = false;
  Simulation sim(s, init.particles, init.box);
  const double g = sim.controlled_rate();  // 0.06 / (eta_f (1 + 2.5 phi)) = 0.4
  EXPECT_NEAR(g, 0.4, 1e-12);
  double dt = s.dt, t = 0.0;
  for (int k = 0; k < 30; ++k) {
    sim.step();
    const double expected = std::min(1e-3 / g, kMaxStepGrowth * dt);
    EXPECT_NEAR((sim.time() - t) / expected, 1.0, 1e-12) << k;
    dt = sim.time() - t;
    t = sim.time();
  }
  EXPECT_NEAR(dt, 1e-3 / g, 1e-15);
}

TEST(StressControl, RestartIsBitIdentical) {
  const PackingResult init = packing(150, 0.55, 14);
  for (OverdampedScheme scheme : {OverdampedScheme::euler, OverdampedScheme::midpoint}) {
    SimulationSettings s = controlled(overdamped(FlowKind::uniaxial, 0.05, 0.02, scheme, true), FlowControl::stress,
                                      0.2, 1e-3);
    s.overdamped.tolerance = 1e-8;
    Simulation a(s, init.particles, init.box), half(s, init.particles, init.box);
    for (int k = 0; k < 30; ++k) {
      a.step();
      if (k < 15) half.step();
    }
    Simulation b(s, half.snapshot());
    for (int k = 0; k < 15; ++k) b.step();
    EXPECT_EQ(a.strain(), b.strain());
    EXPECT_EQ(a.time(), b.time());
    EXPECT_EQ(a.controlled_rate(), b.controlled_rate());
    const SimulationSnapshot x = a.snapshot(), y = b.snapshot();
    for (std::size_t i = 0; i < x.particles.size(); ++i) {
      ASSERT_EQ(x.particles.position[i].x, y.particles.position[i].x);
      ASSERT_EQ(x.particles.velocity[i].y, y.particles.velocity[i].y);
    }
  }
}

namespace {

Config stress_config(const fs::path& dir, double strain) {
  return parse_config("[system]\nN = 150\nphi = 0.5\nseed = 3\n"
                      "[fluid]\neta_f = 0.5\n"
                      "[contacts]\nk_n = 2000.0\nmu = 1.0\n"
                      "[flow]\nrate = 0.05\ncontrol = \"stress\"\nstress = 0.2\n"
                      "[run]\nintegrator = \"overdamped\"\nwindow = [0.01, 0.03]\n"
                      "[output]\ninterval = 0.002\ncheckpoint_interval = 0.005\n",
                      "stress.toml",
                      {"output.dir=\"" + dir.string() + "\"", "run.strain=" + std::to_string(strain)});
}
}  // namespace

TEST(StressControl, RunnerResumeIsBitIdenticalAndTheSummaryReportsTheMeasuredRate) {
  const fs::path base = fs::temp_directory_path() / "rheodem_test_stress_resume";
  fs::remove_all(base);
  ASSERT_TRUE(rheodem::fixtures::run_full_and_resumed(base, stress_config, 0.013, 0.03, {2, 2, 2}));
  const std::string full = read_text(base / "full" / "timeseries.csv");
  EXPECT_EQ(full, read_text(base / "split" / "timeseries.csv"));
  EXPECT_GT(std::count(full.begin(), full.end(), '\n'), 14);
  const auto j = nlohmann::json::parse(read_text(base / "full" / "summary.json"));
  EXPECT_EQ(j["parameters"]["control"]["kind"], "stress");
  const double mean_rate = j["steady"]["averages"]["rate"]["mean"].get<double>();
  EXPECT_EQ(j["parameters"]["rate"].get<double>(), mean_rate);
  EXPECT_GT(j["run"]["final_strain"].get<double>(), 0.03);
  EXPECT_LT(j["run"]["final_strain"].get<double>(), 0.03 + 2e-3);
  // viscosity = stress / (eta_f rate) row by row, so its mean is at least target / (eta_f mean rate)
  const double eta = j["steady"]["averages"]["eta_rel"]["mean"].get<double>();
  EXPECT_GT(eta * 0.5 * mean_rate / 0.2, 0.9);
}

TEST(StressControl, ConfigurationErrorsNameTheField) {
  auto error_of = [](const std::string& text) {
    try {
      parse_config(text, "c.toml", {});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("[flow]\ncontrol = \"stress\"\nstress = 1.0\n").find("needs run.integrator = \"overdamped\""),
            std::string::npos);
  EXPECT_NE(error_of("[run]\nintegrator = \"overdamped\"\n[flow]\ncontrol = \"stress\"\n").find("needs flow.stress"),
            std::string::npos);
  EXPECT_NE(error_of("[run]\nintegrator = \"overdamped\"\n[flow]\nstress = 1.0\n").find("only read with flow.control"),
            std::string::npos);
  EXPECT_NE(error_of("[run]\nintegrator = \"overdamped\"\n[flow]\ncontrol = \"pressure\"\npressure = -1.0\n")
                .find("flow.pressure"),
            std::string::npos);
  EXPECT_NE(error_of("[run]\nintegrator = \"overdamped\"\ndt = 0.01\n[flow]\ncontrol = \"stress\"\nstress = 1.0\n")
                .find("leave run.dt out"),
            std::string::npos);
  EXPECT_NE(error_of("[run]\nintegrator = \"overdamped\"\n[flow]\ncontrol = \"strain\"\n").find("flow.control"),
            std::string::npos);
}

// The explicit springs' bound on a stress-controlled step is the one derive() states,
// dashpot included: (6 pi eta_f a + 2 gamma_n) / k_n per relaxation time (it had drifted
// to leave the dashpot out).
TEST(StressControl, TheStepBoundOfExplicitSpringsIsDerivesWithTheDashpot) {
  const Config c = parse_config(
      "[run]\nintegrator = \"overdamped\"\n[overdamped]\nsprings = \"explicit\"\n[contacts]\ndashpot_n = 2.0\n"
      "k_n = 1000.0\n[flow]\ncontrol = \"stress\"\nstress = 0.01\n",
      "case.toml", {});
  const DerivedNumbers d = derive(c);
  const double expected = (6.0 * kPi * c.fluid.eta_f * c.system.radius + 2.0 * 2.0) / 1000.0;
  EXPECT_NEAR(d.relaxation_time, expected, 1e-15 * expected);
  EXPECT_EQ(simulation_settings(c, d.dt).max_dt, c.overdamped.explicit_fraction * d.relaxation_time);
}
