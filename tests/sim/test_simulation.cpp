// The composed time loop: affine motion and the Einstein viscosity with pair forces
// off, across many tilt remaps; independence of the thread count (bit for bit) and of
// the neighbour-list rebuild schedule (contact history carried across rebuilds).
#include <gtest/gtest.h>
#include <omp.h>

#include <limits>

#include "init/packing.hpp"
#include "sim/simulation.hpp"
#include "test_support.hpp"

using namespace rheodem;

using fixtures::packing;

namespace {
SimulationSettings base_settings(double rate, double dt) {
  return fixtures::model_settings(FlowKind::shear, rate, dt);
}
}  // namespace

TEST(Simulation, WithoutPairForcesParticlesFollowTheAffineShearAndGiveEinsteinViscosity) {
  const PackingResult init = packing(200, 0.3, 4);
  SimulationSettings s = base_settings(1.0, 0.01);
  s.interactions.lubrication = false;
  s.interactions.contacts = false;
  Simulation sim(s, init.particles, init.box);
  const std::vector<Vec3> x0 = init.particles.position;
  const double phi = 0.3;
  long last_epoch_changes = 0;
  double last_tilt = sim.box().lattice()(0, 1);
  while (sim.strain() < 5.0 - 1e-9) {
    sim.step();
    const double tilt = sim.box().lattice()(0, 1);
    if (tilt < last_tilt) ++last_epoch_changes;
    last_tilt = tilt;
  }
  EXPECT_GE(last_epoch_changes, 4) << "the run must cross several tilt remaps";
  const double strain = sim.strain();
  double worst_x = 0.0, worst_v = 0.0;
  const Particles& now = sim.particles();
  for (std::size_t k = 0; k < x0.size(); ++k) {
    const Vec3 x = x0[now.id[k]];
    const Vec3 expected = x + Vec3{strain * x.y, 0, 0};
    worst_x = std::max(worst_x, norm(sim.box().minimum_image(now.position[k], expected)));
    worst_v = std::max(worst_v, norm(now.velocity[k] - sim.flow().velocity(now.position[k])));
  }
  EXPECT_LT(worst_x, 1e-9);
  EXPECT_LT(worst_v, 1e-12);
  const Sample m = sim.measure();
  EXPECT_NEAR(m.flow.viscosity / (1.0 + 2.5 * phi), 1.0, 1e-6);
  EXPECT_NEAR(m.flow.n1, 0.0, 1e-15);
  EXPECT_NEAR(m.flow.pressure, 0.0, 1e-15);
}

// The stress by law needs each pair's lubrication force, which velocity-Verlet's pair loop
// keeps only from a set strain on (a run keeps them at its rows): a state measured without
// them is refused, one measured with them has the same stress as a run that keeps them at
// every step, and keeping them or not changes no bit of the trajectory.
TEST(Simulation, StressPartsAreKeptFromTheStrainAskedAndMeasuringWithoutThemIsRefused) {
  const PackingResult pk = packing(60, 0.5, 4);
  const SimulationSettings s = base_settings(0.05, 5e-4);
  Simulation always(s, pk.particles, pk.box), sparing(s, pk.particles, pk.box);
  sparing.keep_stress_parts_from(std::numeric_limits<double>::infinity());
  for (int k = 0; k < 200; ++k) {
    always.step();
    sparing.step();
  }
  EXPECT_THROW(sparing.measure(), std::logic_error);
  sparing.keep_stress_parts_from(sparing.strain() + 0.5 * 0.05 * 5e-4);  // the next step's
  always.step();
  sparing.step();
  const Sample a = always.measure(), b = sparing.measure();
  ASSERT_NE(a.stress.of(PairLaw::lubrication)(0, 1), 0.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(a.stress.total()(i, j), b.stress.total()(i, j));
  const Particles p = in_id_order(always.particles()), q = in_id_order(sparing.particles());
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(p.position[i], q.position[i]);
}

TEST(Simulation, ResultsAreBitIdenticalForAnyThreadCount) {
  const PackingResult init = packing(300, 0.55, 6);
  const SimulationSettings s = base_settings(0.02, 2e-4);
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Simulation sim(s, init.particles, init.box);
    for (int k = 0; k < 300; ++k) sim.step();
    return sim.snapshot();
  };
  const SimulationSnapshot a = run(1), b = run(2);
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.position[i].x, b.particles.position[i].x);
    ASSERT_EQ(a.particles.velocity[i].y, b.particles.velocity[i].y);
    ASSERT_EQ(a.particles.angular_velocity[i].z, b.particles.angular_velocity[i].z);
  }
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
}

TEST(Simulation, NeighbourRebuildScheduleDoesNotChangeTheFrictionalDynamics) {
  // A small skin rebuilds far more often; if tangential springs were lost at a rebuild
  // the frictional forces (and the trajectories) would differ at first order.
  const PackingResult init = packing(300, 0.58, 12);
  SimulationSettings wide = base_settings(0.05, 2e-4);
  SimulationSettings narrow = wide;
  narrow.skin = 0.004;
  Simulation a(wide, init.particles, init.box), b(narrow, init.particles, init.box);
  for (int k = 0; k < 1500; ++k) {
    a.step();
    b.step();
  }
  ASSERT_GT(b.neighbour_builds(), 5 * a.neighbour_builds());
  const Sample sa = a.measure(), sb = b.measure();
  ASSERT_GT(sa.contacts.contacts, 20);
  double springs = 0.0;
  for (const auto& c : a.snapshot().contacts) springs += norm(c.spring);
  ASSERT_GT(springs, 0.0);
  // The two runs sort their particles at different rebuilds: compare by id.
  const Particles pa = in_id_order(a.particles()), pb = in_id_order(b.particles());
  double worst = 0.0;
  for (std::size_t i = 0; i < init.particles.size(); ++i)
    worst = std::max(worst, norm(a.box().minimum_image(pa.position[i], pb.position[i])));
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(sa.stress.of(PairLaw::contact)(0, 1), sb.stress.of(PairLaw::contact)(0, 1), 1e-7 * std::abs(sa.stress.of(PairLaw::contact)(0, 1)));
}

TEST(Simulation, SpatialSortingChangesNothingButTheStorageOrder) {
  // Sorting reorders the pair loop, so sums round differently: trajectories agree to
  // round-off over a few hundred steps of a dense frictional system (the rebuild test
  // above shows that a lost spring would show at first order), and the sorted run
  // really reorders its storage.
  const PackingResult init = packing(300, 0.58, 12);
  SimulationSettings sorted = base_settings(0.05, 2e-4);
  sorted.skin = 0.01;  // frequent rebuilds, hence frequent re-sorts
  SimulationSettings unsorted = sorted;
  unsorted.sort = false;
  Simulation a(sorted, init.particles, init.box), b(unsorted, init.particles, init.box);
  for (int k = 0; k < 1500; ++k) {
    a.step();
    b.step();
  }
  ASSERT_GT(a.neighbour_builds(), 5);
  ASSERT_TRUE(consistent(a.particles()));
  int moved = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) moved += a.particles().id[i] != int(i);
  EXPECT_GT(moved, 250);
  for (std::size_t i = 0; i < b.particles().size(); ++i) ASSERT_EQ(b.particles().id[i], int(i));
  const Sample sa = a.measure(), sb = b.measure();
  ASSERT_GT(sa.contacts.contacts, 20);
  EXPECT_EQ(sa.contacts.contacts, sb.contacts.contacts);
  const Particles pa = in_id_order(a.particles());
  double worst = 0.0;
  for (std::size_t i = 0; i < init.particles.size(); ++i)
    worst = std::max(worst, norm(a.box().minimum_image(pa.position[i], b.particles().position[i])));
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(sa.stress.of(PairLaw::contact)(0, 1), sb.stress.of(PairLaw::contact)(0, 1), 1e-7 * std::abs(sa.stress.of(PairLaw::contact)(0, 1)));
  EXPECT_NEAR(sa.stress.of(PairLaw::lubrication)(0, 1), sb.stress.of(PairLaw::lubrication)(0, 1),
              1e-7 * std::abs(sa.stress.of(PairLaw::lubrication)(0, 1)));
}

TEST(Simulation, StopsWithTheParticlesNamedWhenOverlapsGrowTooLarge) {
  const PackingResult init = packing(200, 0.55, 2);
  SimulationSettings s = base_settings(0.5, 2e-3);
  s.interactions.contact.k_n = 1.0;  // far too soft for this rate
  s.interactions.contact.k_t = 0.3;
  s.max_overlap = 0.02;
  Simulation sim(s, init.particles, init.box);
  try {
    for (int k = 0; k < 20000; ++k) sim.step();
    FAIL() << "the run should have stopped";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("exceeds run.max_overlap"), std::string::npos) << what;
    EXPECT_NE(what.find("between particles"), std::string::npos) << what;
    EXPECT_GT(e.step(), 0);
  }
}

TEST(Simulation, StopsWithTheParticleNamedOnANonFiniteState) {
  const PackingResult init = packing(200, 0.5, 2);
  const SimulationSettings s = base_settings(0.02, 2e-4);
  Simulation sim(s, init.particles, init.box);
  SimulationSnapshot snap = sim.snapshot();
  // The particle with id 41 (named 42), wherever the spatial sort stored it.
  snap.particles.velocity[snap.particles.index_of_id()[41]].y =
      std::numeric_limits<double>::quiet_NaN();
  Simulation broken(s, snap);
  try {
    broken.step();
    FAIL() << "the run should have stopped";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("particle 42"), std::string::npos) << what;
    EXPECT_NE(what.find("step 1"), std::string::npos) << what;
  }
}
