// Flow protocols: segment timing, a segment change against continuing a checkpoint in the
// new flow, oscillatory shear and extension (affine motion, Einstein stress in phase with
// the rate, the cell back after whole periods), unbounded uniaxial-then-biaxial in one
// Kraynik-Reinelt lattice, restart inside a protocol, and the configuration's checks.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "box/lattice_reduction.hpp"
#include "box/matrix_exponential.hpp"
#include "core/constants.hpp"
#include "config/config.hpp"
#include "sim/protocol.hpp"
#include "sim/simulation.hpp"
#include "test_support.hpp"

using namespace rheodem;

namespace {

Segment steady(FlowKind k, double rate, double strain, Boundaries b) {
  Segment s;
  s.flow = k;
  s.gradient = preset_gradient(k);
  s.rate = rate;
  s.strain = strain;
  s.boundaries = b;
  return s;
}

Segment oscillation(FlowKind k, double amplitude, double frequency, double cycles, Boundaries b) {
  Segment s = steady(k, amplitude * frequency, 2.0 * kPi * cycles * amplitude, b);
  s.oscillatory = true;
  s.amplitude = amplitude;
  s.frequency = frequency;
  return s;
}


void expect_same_state(const Simulation& a, const Simulation& b, const std::string& what) {
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    ASSERT_EQ(a.particles().id[i], b.particles().id[i]) << what;
    ASSERT_EQ(a.particles().position[i], b.particles().position[i]) << what << " particle " << i;
    ASSERT_EQ(a.particles().velocity[i], b.particles().velocity[i]) << what << " particle " << i;
    ASSERT_EQ(a.particles().angular_velocity[i], b.particles().angular_velocity[i]) << what;
  }
}

}  // namespace

TEST(Protocol, SegmentsStartOnWholeStepsAndTheStrainCoordinateIsContinuous) {
  const std::vector<Segment> p = {steady(FlowKind::shear, 0.5, 0.1, Boundaries::lees_edwards),
                                  steady(FlowKind::planar, 0.25, 0.05, Boundaries::deforming),
                                  oscillation(FlowKind::shear, 0.01, 2.0, 1.5, Boundaries::lees_edwards)};
  const double dt = 1e-3;
  const std::vector<long> b = segment_begins(p, dt);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[1], 200);   // 0.1 / 0.5 / 1e-3
  EXPECT_EQ(b[2], 400);   // + 0.05 / 0.25 / 1e-3
  EXPECT_EQ(b[3], 400 + long(std::llround(1.5 * 2.0 * kPi / 2.0 / dt)));
  EXPECT_EQ(segment_of(b, 0), 0);
  EXPECT_EQ(segment_of(b, 200), 0);  // the step that ends segment 0 still belongs to it
  EXPECT_EQ(segment_of(b, 201), 1);
  EXPECT_EQ(segment_of(b, b[3] + 5), 2);
  // Oscillation: gamma = gamma0 sin(omega tau), rate its derivative.
  EXPECT_NEAR(p[2].cell_strain(0.25 * kPi), 0.01, 1e-15);
  EXPECT_NEAR(p[2].rate_at(0.5 * kPi), -0.02, 1e-15);

  const auto init = fixtures::packing(200, 0.3, 2);
  SimulationSettings s = fixtures::model_settings(FlowKind::shear, 0.5, dt);
  s.protocol = p;
  Simulation sim(s, init.particles, init.box);
  double last = 0.0;
  while (sim.steps() < b[3]) {
    sim.step();
    const double ds = sim.strain() - last;
    const double per_step = sim.protocol()[sim.segment()].rate * dt;
    EXPECT_NEAR(ds, per_step, 1e-12) << "step " << sim.steps();
    last = sim.strain();
    if (sim.steps() == b[1] + 1) {
      EXPECT_EQ(sim.measure().segment, 1);
    }
  }
  // Segments last whole steps: the total is within a step's strain of the nominal one.
  EXPECT_NEAR(sim.strain(), 0.1 + 0.05 + 2.0 * kPi * 1.5 * 0.01, 0.5 * 0.02 * dt);
  EXPECT_EQ(sim.measure().segment, 2);
}

TEST(Protocol, SegmentChangeMatchesContinuingACheckpointInTheNewFlow) {
  // Uniaxial then biaxial, frictional contacts and lubrication: a protocol run against a
  // uniaxial run whose snapshot at the segment's end starts a biaxial run (as
  // system.initial_state = a checkpoint does). Same contacts and springs are carried; the
  // state must agree to the last bit.
  const double dt = 2e-3;
  const auto init = fixtures::packing(400, 0.45, 4, {1.6, 1.6, 1.0});
  SimulationSettings uni = fixtures::model_settings(FlowKind::uniaxial, 0.5, dt);
  SimulationSettings bi = fixtures::model_settings(FlowKind::biaxial, 0.5, dt);
  SimulationSettings both = uni;
  both.protocol = {steady(FlowKind::uniaxial, 0.5, 0.2, Boundaries::deforming),
                   steady(FlowKind::biaxial, 0.5, 0.1, Boundaries::deforming)};
  Simulation protocol(both, init.particles, init.box);
  Simulation first(uni, init.particles, init.box);
  const long change = protocol.segment_begins()[1];
  while (protocol.steps() < change) {
    protocol.step();
    first.step();
  }
  expect_same_state(protocol, first, "before the change");
  const SimulationSnapshot snap = first.snapshot();
  std::size_t touching = 0;
  for (const StoredContact& k : snap.contacts) touching += k.touching;
  EXPECT_GT(touching, 50u);
  Simulation second = Simulation::continue_in_new_flow(bi, snap);
  for (int k = 0; k < 100; ++k) {
    protocol.step();
    second.step();
  }
  expect_same_state(protocol, second, "after the change");
  EXPECT_NEAR(protocol.strain(), 0.2 + second.strain(), 1e-12);
  const Sample a = protocol.measure(), b = second.measure();
  EXPECT_EQ(a.flow.viscosity, b.flow.viscosity);
  EXPECT_EQ(a.contacts.mean_contacts, b.contacts.mean_contacts);
  EXPECT_EQ(a.segment, 1);
}

TEST(Protocol, OscillationsFollowTheAffineFlowWithTheEinsteinStressInPhase) {
  struct Case {
    FlowKind flow;
    Boundaries b;
  };
  for (const Case& c : {Case{FlowKind::shear, Boundaries::lees_edwards}, Case{FlowKind::uniaxial, Boundaries::deforming},
                        Case{FlowKind::planar, Boundaries::kraynik_reinelt}}) {
    const Mat3 g = preset_gradient(c.flow);
    const auto shape = required_cell_shape(c.b, g);
    const auto init = fixtures::packing_in(shape ? *shape : Mat3::identity(), 300, 0.2, 6);
    SimulationSettings s = fixtures::model_settings(c.flow, 0.1, 0.01);
    s.interactions.lubrication = false;
    s.interactions.contacts = false;
    const double gamma0 = 0.3, omega = 0.5;
    s.protocol = {oscillation(c.flow, gamma0, omega, 2.0, c.b)};
    Simulation sim(s, init.particles, init.box);
    const long end = sim.segment_begins()[1];
    int checked = 0;
    while (sim.steps() < end) {
      sim.step();
      if (sim.steps() % 50) continue;
      const Sample m = sim.measure();
      const double tau = double(sim.steps()) * s.dt;
      EXPECT_NEAR(m.rate, gamma0 * omega * std::cos(omega * tau), 1e-12);
      if (std::abs(std::cos(omega * tau)) < 0.3) continue;
      // eta_rel is the scalar stress over eta_f gamma0 omega: Einstein in phase with the rate.
      EXPECT_NEAR(m.flow.viscosity / (m.rate / (gamma0 * omega)),
                  (1.0 + 2.5 * 0.2) * newtonian_trouton(c.flow), 1e-6 * newtonian_trouton(c.flow))
          << flow_name(c.flow) << " tau " << tau;
      ++checked;
    }
    EXPECT_GT(checked, 10);
    // Affine motion: x = exp(G gamma(t)) x0 up to a lattice vector; after whole periods the
    // cell is the starting cell's lattice again.
    const double gamma = gamma0 * std::sin(omega * double(end) * s.dt);
    const Mat3 d = matrix_exponential(gamma * g);
    const Particles now = in_id_order(sim.particles());
    double worst = 0.0;
    for (std::size_t i = 0; i < now.size(); ++i)
      worst = std::max(worst, norm(sim.box().minimum_image(now.position[i], d * init.particles.position[i])));
    EXPECT_LT(worst, 1e-9) << flow_name(c.flow);
    const Mat3 c0 = inverse(init.box.lattice()) * sim.box().lattice();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(c0(i, j), std::round(c0(i, j)), 1e-6 + 2.0 * std::abs(gamma)) << flow_name(c.flow);
    EXPECT_NEAR(sim.box().volume(), init.box.volume(), 1e-9 * init.box.volume());
  }
}

TEST(Protocol, UniaxialThenBiaxialRunsUnboundedInOneKraynikReineltLattice) {
  // Strain 4 of uniaxial then 4 of biaxial would thin any deforming cell of this size
  // below two list ranges many times over; the generalised lattice stays wide.
  const Boundaries b = Boundaries::generalised_kraynik_reinelt;
  const auto init = fixtures::packing_in(*required_cell_shape(b, preset_gradient(FlowKind::uniaxial)), 300, 0.2, 8);
  SimulationSettings s = fixtures::model_settings(FlowKind::uniaxial, 0.2, 0.01);
  s.interactions.lubrication = false;
  s.interactions.contacts = false;
  s.protocol = {steady(FlowKind::uniaxial, 0.2, 4.0, b), steady(FlowKind::biaxial, 0.2, 4.0, b)};
  Simulation sim(s, init.particles, init.box);
  double thinnest = 1e300;
  while (sim.steps() < sim.segment_begins().back()) {
    sim.step();
    thinnest = std::min(thinnest, smallest_plane_width(sim.box().lattice()));
  }
  EXPECT_GT(thinnest, 0.75 * std::cbrt(init.box.volume()));
  // The affine map of the whole protocol: uniaxial exp(4 G_u), then biaxial exp(4 G_b).
  const Mat3 d = matrix_exponential(4.0 * preset_gradient(FlowKind::biaxial)) *
                 matrix_exponential(4.0 * preset_gradient(FlowKind::uniaxial));
  const Particles now = in_id_order(sim.particles());
  double worst = 0.0;
  for (std::size_t i = 0; i < now.size(); ++i)
    worst = std::max(worst, norm(sim.box().minimum_image(now.position[i], d * init.particles.position[i])));
  EXPECT_LT(worst, 1e-12 * std::exp(8.0) * std::cbrt(init.box.volume()));
  EXPECT_NEAR(sim.measure().flow.viscosity, 6.0 * (1.0 + 2.5 * 0.2), 1e-6 * 6.0);
}

TEST(Protocol, RestartInsideAnOscillatorySegmentIsBitIdentical) {
  const auto init = fixtures::packing(300, 0.4, 5);
  SimulationSettings s = fixtures::model_settings(FlowKind::shear, 0.5, 2e-3);
  s.protocol = {steady(FlowKind::shear, 0.5, 0.1, Boundaries::lees_edwards),
                oscillation(FlowKind::shear, 0.05, 5.0, 1.0, Boundaries::lees_edwards)};
  Simulation a(s, init.particles, init.box);
  for (int k = 0; k < 160; ++k) a.step();
  ASSERT_EQ(a.segment(), 1);
  Simulation b(s, a.snapshot());
  for (int k = 0; k < 200; ++k) {
    a.step();
    b.step();
  }
  expect_same_state(a, b, "after the restart");
  EXPECT_EQ(a.measure().flow.viscosity, b.measure().flow.viscosity);
}

namespace {
std::string config_error(const std::string& text) {
  try {
    parse_config(text, "p.toml", {});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Protocol, ConfigurationReadsSegmentsAndLocatesEveryMistake) {
  const Config c = parse_config(R"([flow]
rate = 0.02
[[protocol]]
flow = "uniaxial"
strain = 3.0
boundaries = "generalised-kraynik-reinelt"
[[protocol]]
flow = "biaxial"
rate = 0.01
strain = 2.0
boundaries = "generalised-kraynik-reinelt"
[[protocol]]
flow = "shear"
amplitude = 0.1
frequency = 2.0
cycles = 3
)",
                                "p.toml", {});
  ASSERT_EQ(c.protocol.size(), 3u);
  EXPECT_EQ(c.protocol[0].rate, 0.02);  // flow.rate by default
  EXPECT_EQ(c.protocol[1].rate, 0.01);
  EXPECT_TRUE(c.protocol[2].oscillatory);
  EXPECT_NEAR(c.protocol[2].rate, 0.2, 1e-15);
  EXPECT_NEAR(c.run.strain, 5.0 + 2.0 * kPi * 3.0 * 0.1, 1e-12);
  EXPECT_EQ(c.flow.type, "uniaxial");
  // The resolved configuration reads back to the same protocol.
  const Config again = parse_config(to_toml(c), "resolved.toml", {});
  ASSERT_EQ(again.protocol.size(), 3u);
  EXPECT_EQ(again.protocol[1].boundaries, "generalised-kraynik-reinelt");
  EXPECT_NEAR(again.run.strain, c.run.strain, 1e-12);

  auto has = [](const std::string& e, const std::string& what) {
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  has(config_error("[[protocol]]\nflow = \"shear\"\n"), "p.toml:1: protocol segment 1 needs strain");
  has(config_error("[[protocol]]\nflow = \"shear\"\nstrain = 1\nspeed = 2\n"), "p.toml:4: protocol segment 1: unknown key 'speed'");
  has(config_error("[[protocol]]\nflow = \"shear\"\namplitude = 0.1\nfrequency = 1\ncycles = 2\nrate = 1\n"),
      "p.toml:6: protocol segment 1: rate is not read for an oscillatory segment");
  has(config_error("[[protocol]]\nflow = \"shear\"\namplitude = 0.1\n"), "an oscillatory segment needs frequency");
  has(config_error("[[protocol]]\nflow = \"uniaxial\"\nstrain = 1\nboundaries = \"kraynik-reinelt\"\n"),
      "does not fit flow = \"uniaxial\"");
  has(config_error("[[protocol]]\nflow = \"shear\"\nstrain = 1\n[[protocol]]\nflow = \"planar\"\nstrain = 1\n"
                   "boundaries = \"kraynik-reinelt\"\n"),
      "after a shear (non-diagonal) segment");
  has(config_error("[run]\nstrain = 4\n[[protocol]]\nflow = \"shear\"\nstrain = 1\n"),
      "p.toml:2: run.strain = 4 disagrees with the protocol's total strain");
  has(config_error("[flow]\ntype = \"planar\"\n[[protocol]]\nflow = \"shear\"\nstrain = 1\n"),
      "disagrees with the first protocol segment's flow");
  has(config_error("[[protocol]]\nflow = \"elongation\"\nstrain = 1\n"), "p.toml:2: protocol segment 1: flow = \"elongation\"");
  has(config_error("[[protocol]]\nflow = \"planar\"\nstrain = -1\n"), "p.toml:3: protocol segment 1: strain = -1");
}

// Deferring each step's last half-kick to the next step's single pass (kick, kick, drift;
// what the runner does) changes nothing: the same state, bit for bit, as complete steps,
// through neighbour rebuilds, a change of segment (the deferred kick with the old flow)
// and an oscillatory segment (never deferred); and while a kick is deferred the state is
// refused to anyone who looks at it.
TEST(Protocol, DeferredHalfKicksGiveTheStateOfCompleteStepsBitForBit) {
  const double dt = 2e-3;
  const auto init = fixtures::packing(300, 0.5, 8);
  SimulationSettings s = fixtures::model_settings(FlowKind::shear, 0.5, dt);
  s.protocol = {steady(FlowKind::shear, 0.5, 0.3, Boundaries::lees_edwards),
                steady(FlowKind::planar, 0.5, 0.1, Boundaries::deforming),
                oscillation(FlowKind::shear, 0.02, 2.0, 0.5, Boundaries::lees_edwards),
                steady(FlowKind::uniaxial, 0.5, 0.05, Boundaries::deforming)};
  Simulation complete(s, init.particles, init.box), deferring(s, init.particles, init.box);
  const long end = complete.segment_begins().back();
  int deferred = 0;
  while (complete.steps() < end) {
    complete.step();
    deferring.step(/*defer_last_kick=*/true);
    if (deferring.step_unfinished()) {
      ++deferred;
      EXPECT_THROW(deferring.particles(), std::logic_error);
      EXPECT_THROW(deferring.measure(), std::logic_error);
      EXPECT_THROW(deferring.snapshot(), std::logic_error);
    }
    if (complete.steps() % 97 == 0) {  // now and then a look at the state
      deferring.finish_step();
      EXPECT_FALSE(deferring.step_unfinished());
      expect_same_state(complete, deferring, "step " + std::to_string(complete.steps()));
      for (std::size_t i = 0; i < complete.particles().size(); ++i) {
        ASSERT_EQ(complete.particles().force[i], deferring.particles().force[i]);
        ASSERT_EQ(complete.particles().torque[i], deferring.particles().torque[i]);
      }
    }
  }
  deferring.finish_step();
  expect_same_state(complete, deferring, "at the end");
  EXPECT_GT(complete.neighbour_builds(), 3);
  // Every step but the oscillatory segment's (and the one before each look) deferred.
  const long oscillating = complete.segment_begins()[3] - complete.segment_begins()[2];
  EXPECT_GT(deferred, int(0.9 * double(end - oscillating)));
  EXPECT_LT(deferred, int(end - oscillating) + 1);
  const Sample a = complete.measure(), b = deferring.measure();
  EXPECT_EQ(a.flow.viscosity, b.flow.viscosity);
  const SimulationSnapshot sa = complete.snapshot(), sb = deferring.snapshot();
  ASSERT_EQ(sa.contacts.size(), sb.contacts.size());
  for (std::size_t k = 0; k < sa.contacts.size(); ++k) ASSERT_EQ(sa.contacts[k].spring, sb.contacts[k].spring);
}
