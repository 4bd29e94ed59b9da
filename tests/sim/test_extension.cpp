// Extensional and general flows: the exponentially deforming cell (exact lengths,
// constant volume), affine motion through many boundary crossings with the Einstein
// Trouton ratios, the velocity jump at a crossing, neighbours in a stretched cell,
// the Einstein stress of a mixed gradient, and contact history across a flow reversal.
#include <gtest/gtest.h>
#include <omp.h>

#include <map>
#include <random>
#include <set>
#include <tuple>

#include "box/deformation.hpp"
#include "box/matrix_exponential.hpp"
#include "state/wrap.hpp"
#include "core/constants.hpp"
#include "init/packing.hpp"
#include "neighbours/pair_list.hpp"
#include "observables/stress.hpp"
#include "sim/simulation.hpp"
#include "test_support.hpp"

using namespace rheodem;

using fixtures::packing;

namespace {
SimulationSettings settings_for(FlowKind k, double rate, double dt) {
  return fixtures::model_settings(k, rate, dt);
}
}  // namespace

TEST(AffineDeformation, LengthsFollowTheExactExponentialAndVolumeIsConserved) {
  const Box b0 = Box::triclinic(20, 15, 8);
  for (FlowKind k : {FlowKind::planar, FlowKind::uniaxial, FlowKind::biaxial}) {
    const Mat3 g = preset_gradient(k);
    const AffineDeformation d(b0, g);
    for (double s : {0.1, 1.0, 2.2, 3.0}) {
      const Box b = d.box_at(s);
      EXPECT_NEAR(b.volume() / b0.volume(), 1.0, 1e-12) << flow_name(k) << " strain " << s;
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(b.lattice()(a, a), b0.lattice()(a, a) * std::exp(g(a, a) * s),
                    1e-15 * b.lattice()(a, a));
      EXPECT_EQ(b.lattice()(0, 1), 0.0);
    }
  }
}

TEST(AffineDeformation, GeneralGradientExponentialIsAccurate) {
  Mat3 g;  // shear plus planar extension
  g(0, 1) = 1.0;
  g(0, 0) = -0.5;
  g(1, 1) = 0.5;
  const Mat3 e = matrix_exponential(2.0 * g);
  const Mat3 back = e * matrix_exponential(-2.0 * g);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(back(i, j), i == j ? 1.0 : 0.0, 1e-13);
  EXPECT_NEAR(determinant(e), 1.0, 1e-13);
  // Upper triangular: the diagonal is exp of the diagonal; the (0,1) entry has the closed
  // form (e^{a s} - e^{b s}) / (a - b) for rates a, b on the diagonal.
  EXPECT_NEAR(e(0, 0), std::exp(-1.0), 1e-15);
  EXPECT_NEAR(e(0, 1), (std::exp(-1.0) - std::exp(1.0)) / (-0.5 - 0.5), 1e-13);
}

TEST(Extension, WithoutPairForcesParticlesFollowTheAffineFlowExactlyThroughBoundaryCrossings) {
  // With pair forces off, U = Gamma (x - x0) is an exact solution of the SLLOD equations
  // (velocity_verlet.hpp) for every periodic image; the stagnation point is moved off the
  // cell centre so that the affine paths cross the faces, each crossing remapping U by
  // -Gamma H m. A wrong remap, or lab-frame Newton (which lags the flow by O(St) and
  // differently for each image), fails by far more than the round-off tolerance.
  struct Case {
    FlowKind kind;
    Vec3 aspect;
    double strain;
  };
  Mat3 mixed;  // a general gradient: shear dUy/dx plus planar extension, not upper-triangular
  mixed(1, 0) = 0.5;
  mixed(0, 0) = 0.25;
  mixed(1, 1) = -0.25;
  for (const Case& c : {Case{FlowKind::planar, {4, 1, 1}, 1.5}, Case{FlowKind::uniaxial, {3, 3, 1}, 2.0},
                        Case{FlowKind::biaxial, {1, 1, 5}, 0.8}, Case{FlowKind::general, {1, 1, 1}, 1.0}}) {
    const PackingResult init = packing(400, 0.2, 5, c.aspect);
    SimulationSettings s = settings_for(c.kind == FlowKind::general ? FlowKind::shear : c.kind, 0.2, 0.01);
    if (c.kind == FlowKind::general) {
      s.flow = FlowKind::general;
      s.gradient = mixed;
      s.boundaries = Boundaries::deforming;
    }
    s.interactions.lubrication = false;
    s.interactions.contacts = false;
    const Mat3& h0 = init.box.lattice();
    s.stagnation_point = Vec3{0.37 * h0(0, 0), -0.29 * h0(1, 1), 0.41 * h0(2, 2)};
    Simulation sim(s, init.particles, init.box);
    while (sim.strain() < c.strain - 1e-9) sim.step();
    const Mat3 d = matrix_exponential(sim.strain() * s.gradient);
    int crossed = 0;
    double worst_x = 0.0, worst_v = 0.0, speed = 0.0;
    const Particles now = in_id_order(sim.particles());
    for (std::size_t i = 0; i < init.particles.size(); ++i) {
      const Vec3 expected = s.stagnation_point + d * (init.particles.position[i] - s.stagnation_point);
      const Image m = sim.box().image_of(expected);
      crossed += (m[0] != 0 || m[1] != 0 || m[2] != 0);
      worst_x = std::max(worst_x, norm(sim.box().minimum_image(now.position[i], expected)));
      const Vec3 u = sim.flow().velocity(now.position[i]);
      worst_v = std::max(worst_v, norm(now.velocity[i] - u));
      speed = std::max(speed, norm(u));
    }
    EXPECT_GT(crossed, 100) << flow_name(c.kind);
    EXPECT_LT(worst_x, 1e-10 * h0(0, 0)) << flow_name(c.kind);
    EXPECT_LT(worst_v, 1e-12 * speed) << flow_name(c.kind);
    // Einstein stress: eta = Tr_N (1 + 5/2 phi).
    const Sample ms = sim.measure();
    EXPECT_NEAR(ms.flow.viscosity / (1.0 + 2.5 * 0.2) / newtonian_trouton(c.kind), 1.0, 1e-6);
  }
}

TEST(Extension, VelocityJumpAtACrossingIsTheImposedFlowTimesTheCellVector) {
  const Box b = AffineDeformation(Box::triclinic(10, 10, 4), preset_gradient(FlowKind::uniaxial)).box_at(0.7);
  const ImposedFlow flow = ImposedFlow::uniaxial(0.3);
  Particles p;
  p.add(b.to_cartesian({1.02, 0.5, -0.01}), 0.5, 1, 1.0);  // beyond +x and below -z
  p.velocity[0] = {0.1, 0.2, 0.3};
  const Vec3 before = p.velocity[0];
  wrap_particles(b, flow.gradient, p);
  const Vec3 jump = p.velocity[0] - before;
  const Vec3 expected = flow.gradient * (b.vector(2) - b.vector(0));  // moved by -a + c
  EXPECT_NEAR(jump.x, expected.x, 1e-15);
  EXPECT_NEAR(jump.y, 0.0, 1e-15);
  EXPECT_NEAR(jump.z, expected.z, 1e-15);
  EXPECT_NEAR(jump.x, 0.15 * b.lattice()(0, 0), 1e-14);  // E_xx = -g/2, crossing -a
}

TEST(Extension, NeighbourListEqualsBruteForceInAStronglyStretchedCell) {
  const Box b = Box::triclinic(40, 3.2, 7);  // only 2 cells across y
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int i = 0; i < 300; ++i) {
    x.push_back(b.to_cartesian({u(rng), u(rng), u(rng)}));
    r.push_back(i % 2 ? 0.7 : 0.5);
  }
  NeighbourList nl(0.025, 0.1);
  nl.build(b, x, r);
  using Key = std::tuple<int, int, int, int, int>;
  std::set<Key> have, want;
  const PairList& l = nl.pairs();
  for (int i = 0; i < 300; ++i)
    for (int q = l.first[i]; q < l.first[i + 1]; ++q)
      have.insert({i, l.partner[q], l.image[q][0], l.image[q][1], l.image[q][2]});
  for (const auto& p : brute_force_pairs(b, x, r, 0.125)) want.insert({p.i, p.j, p.image[0], p.image[1], p.image[2]});
  EXPECT_GT(want.size(), 100u);
  EXPECT_EQ(have, want);
  EXPECT_EQ(have.size(), std::size_t(l.size())) << "no pair listed twice";
}

TEST(Extension, MixedGradientGivesTheEinsteinStressComponentByComponent) {
  Mat3 g;
  g(0, 1) = 0.02;  // shear
  g(0, 0) = -0.01;  // plus planar extension
  g(1, 1) = 0.01;
  const ImposedFlow f = ImposedFlow::from_gradient(g, 0.02);
  Particles p;
  p.add({0, 0, 0}, 0.5, 1, 1.0);
  p.add({2, 2, 2}, 0.7, 2, 1.0);
  const Box box = Box::triclinic(6, 6, 6);
  const double phi = solid_volume(p) / box.volume(), eta = 0.1;
  NeighbourList nl(0.0, 0.1);
  nl.build(box, p.position, p.radius);
  PairBuffers b;
  b.resize(nl.pairs().size());
  ContactHistory h;
  h.resize(nl.pairs().size());
  InteractionSettings only_fluid;
  only_fluid.eta_f = eta;
  const Mat3 sigma = measure_stress(box, f, p, nl.pairs(), b, h, only_fluid).total();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(sigma(i, j), 2 * eta * (1 + 2.5 * phi) * f.strain_rate(i, j), 1e-15) << i << j;
  EXPECT_NEAR(f.strain_rate(0, 1), 0.01, 1e-16);
  EXPECT_NEAR(f.angular_velocity.z, -0.01, 1e-16);
  EXPECT_NEAR(f.strain_rate_magnitude(), std::sqrt(2 * (2 * 1e-4 + 2 * 1e-4)), 1e-15);
  EXPECT_NEAR(flow_observables(FlowKind::general, sigma, f.strain_rate, 0.02, eta).viscosity,
              1 + 2.5 * phi, 1e-12);
}

TEST(Extension, BiaxialStartedFromAUniaxialStateKeepsEveryContactsHistory) {
  const PackingResult init = packing(300, 0.58, 4, {2, 2, 1});
  Simulation uni(settings_for(FlowKind::uniaxial, 0.05, 2e-4), init.particles, init.box);
  for (int k = 0; k < 800; ++k) uni.step();
  const SimulationSnapshot end = uni.snapshot();
  ASSERT_GT(end.contacts.size(), 30u);
  int loaded = 0;
  for (const auto& c : end.contacts) loaded += norm(c.spring) > 0.0;
  ASSERT_GT(loaded, 10);
  Simulation bi = Simulation::continue_in_new_flow(settings_for(FlowKind::biaxial, 0.05, 2e-4), end);
  EXPECT_EQ(bi.steps(), 0);
  EXPECT_EQ(bi.strain(), 0.0);
  const Mat3& h = bi.box().lattice();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(h(i, j), end.lattice(i, j));
  // The new cell's list is built afresh, so pairs come in another order: match by particles.
  std::map<std::pair<int, int>, Vec3> before;
  for (const auto& c : end.contacts) before[{c.i, c.j}] = c.spring;
  const auto kept = bi.snapshot().contacts;
  ASSERT_EQ(kept.size(), end.contacts.size());
  for (const auto& c : kept) {
    const auto it = before.find({c.i, c.j});
    ASSERT_NE(it, before.end()) << "contact " << c.i << "-" << c.j << " is new";
    EXPECT_LT(norm(c.spring - it->second), 1e-12 * norm(it->second) + 1e-300);
  }
  // Non-affine velocities carry over into the new flow.
  const Particles before_p = in_id_order(end.particles), after_p = in_id_order(bi.particles());
  for (std::size_t i = 0; i < 300; i += 37) {
    const Vec3 u_old = before_p.velocity[i] - end.velocity_gradient * before_p.position[i];
    const Vec3 u_new = after_p.velocity[i] - bi.flow().velocity(after_p.position[i]);
    EXPECT_LT(norm(u_new - u_old), 1e-12);
  }
  for (int k = 0; k < 50; ++k) bi.step();  // and it runs
}
