// The screened electrostatic repulsion (forces/repulsion.hpp), a pair law added in one
// file: the law against its closed form, the pair loop (scalar and SIMD stages) against
// the law, its own part of the stress, both integrators against the exact separation of
// two spheres it pushes apart through Stokes drag, and a dense run.
#include <gtest/gtest.h>

#include <cmath>

#include "core/constants.hpp"
#include "forces/interactions.hpp"
#include "forces/pair_geometry.hpp"
#include "neighbours/pair_list.hpp"
#include "observables/stress.hpp"
#include "test_support.hpp"

using namespace rheodem;
using namespace rheodem::fixtures;

namespace {
constexpr double kA = 0.5, kEta = 0.1;

RepulsionParams params() { return {2.0, 0.01, 0.1}; }  // F0, lambda_D = 0.02 a, h_cut = 0.2 a
}  // namespace

TEST(Repulsion, ClosedForm) {
  const RepulsionParams p = params();
  EXPECT_DOUBLE_EQ(repulsion_magnitude(0.0, p), 2.0);
  EXPECT_DOUBLE_EQ(repulsion_magnitude(0.01, p), 2.0 / std::exp(1.0));  // F0 / e one Debye length out
  EXPECT_DOUBLE_EQ(repulsion_magnitude(-0.003, p), 2.0);                // constant in contact
  EXPECT_TRUE(repulsion_acts(0.1, p));
  EXPECT_FALSE(repulsion_acts(0.1000001, p));
  // The stiffness is -d|F|/dh (central differences: error ~ (dh / lambda)^2 / 6 = 1.7e-9).
  for (double h : {1e-4, 0.005, 0.03, 0.09}) {
    const double dh = 1e-6;
    const double numeric = -(repulsion_magnitude(h + dh, p) - repulsion_magnitude(h - dh, p)) / (2 * dh);
    EXPECT_NEAR(repulsion_stiffness(h, p), numeric, 1e-8 * numeric) << h;
  }
  EXPECT_EQ(repulsion_stiffness(-0.001, p), 0.0);
  EXPECT_EQ(repulsion_stiffness(0.2, p), 0.0);
  EXPECT_DOUBLE_EQ(repulsion_max_stiffness(p), 200.0);
  const Vec3 f = repulsion_force(Vec3{0, 0.6, 0.8}, 0.02, p);
  EXPECT_DOUBLE_EQ(norm(f), 2.0 * std::exp(-2.0));
  EXPECT_GT(f.z, 0.0);  // on particle 1, along n from 2 to 1: apart
}

// Pairs at gaps inside, at the edge of and beyond the range, and one in contact (the last
// across the periodic boundary), in a quiescent fluid with lubrication and contacts off:
// each particle's force is the sum of the law's over its pairs, in both pair-loop stages.
TEST(Repulsion, PairLoopGivesTheLawOnEveryPairInRange) {
  for (const bool lanes : {false, true}) {
    SCOPED_TRACE(lanes ? "lanes" : "scalar");
    InteractionSettings s;
    s.lubrication = false;
    s.contacts = false;
    s.repulsion = true;
    s.eta_f = kEta;
    s.rep = params();
    s.simd_lanes = lanes;
    const Box box = Box::triclinic(6, 6, 6);
    Particles p;
    const double gaps[] = {0.004, 0.05, 0.099, 0.15, -0.002};
    const Vec3 dir = Vec3{0.3, -0.4, 0.866} / norm(Vec3{0.3, -0.4, 0.866});
    // Into the cell [-3, 3)^3 (the last pair straddles its corner).
    const auto inside = [](Vec3 x) {
      for (double* c : {&x.x, &x.y, &x.z}) *c = *c < -3.0 ? *c + 6.0 : *c >= 3.0 ? *c - 6.0 : *c;
      return x;
    };
    for (int k = 0; k < 5; ++k) {
      const Vec3 base = k < 4 ? Vec3{-2.0 + k * 1.6, -2.0 + 1.0 * k, 0.0} : Vec3{-2.9, -2.9, -2.9};
      const double a2 = 1.4 * kA;
      p.add(base, kA, 2 * k, 1.0);
      p.add(inside(base - (kA + a2 + gaps[k]) * dir), a2, 2 * k + 1, 1.0);
    }
    NeighbourList nl(s.rep.h_cut, 0.1);
    nl.build(box, p.position, p.radius);
    ContactHistory h;
    PairBuffers b;
    compute_forces(box, ImposedFlow::simple_shear(0.0), nl.pairs(), s, 0.0, p, h, b);
    for (int k = 0; k < 5; ++k) {
      const double expected = repulsion_acts(gaps[k], s.rep) ? repulsion_magnitude(gaps[k], s.rep) : 0.0;
      const Vec3 f1 = p.force[2 * k], f2 = p.force[2 * k + 1];
      EXPECT_NEAR(dot(f1, dir), expected, 1e-9 * s.rep.f0) << k;  // (the gaps are set to rounding)
      EXPECT_NEAR(norm(f1 + f2), 0.0, 1e-15) << k;
      EXPECT_NEAR(norm(f1 - dot(f1, dir) * dir), 0.0, 1e-12) << k;
      EXPECT_EQ(norm(p.torque[2 * k]), 0.0);
    }
  }
}

// A touching pair with all three laws acting: the stress has a part per law, each that
// law's force alone (lubrication from the pair loop's kept force, contact from the spring,
// repulsion from the geometry), and the three forces add up to the pair's.
TEST(Repulsion, StressIsSplitByLawAndTheLawsAddUpToThePairForce) {
  InteractionSettings s;
  s.eta_f = kEta;
  s.lub = {kEta, 0.05 * kA, 0.001 * kA};
  s.contact = {5000.0, 5000.0 * 2 / 7.0, 1.0};
  s.repulsion = true;
  s.rep = params();
  const ImposedFlow flow = ImposedFlow::simple_shear(0.1);
  Particles p = touching_sliding_pair(flow);
  const Box box = Box::triclinic(8, 8, 8);
  NeighbourList nl(reach_beyond_contact(s), 0.1);
  nl.build(box, p.position, p.radius);
  ASSERT_EQ(nl.pairs().size(), 1);
  ContactHistory h;
  PairBuffers b;
  for (int step = 0; step < 3; ++step) compute_forces(box, flow, nl.pairs(), s, 1e-3, p, h, b);
  const StressParts st = measure_stress(box, flow, p, nl.pairs(), b, h, s);
  const PairGeometry g = listed_pair_geometry(box, p, nl.pairs(), 0, 0);
  ASSERT_LT(g.gap, 0.0);
  const PairKinematics k = pair_kinematics(g, flow, p);
  const Vec3 fh = lubrication_force(k, s.lub).force1;
  const Vec3 fc = spring_contact_force(g.r, g.a1, g.a2, h.spring[0], s.contact);
  const Vec3 fr = repulsion_force(g.n, g.gap, s.rep);
  EXPECT_DOUBLE_EQ(norm(fr), s.rep.f0);  // in contact: F0
  const double v = box.volume();
  const Mat3 lub = (-0.5 / v) * (outer(fh, g.r) + outer(g.r, fh)), con = (-1.0 / v) * outer(fc, g.r),
             rep = (-1.0 / v) * outer(fr, g.r);
  const double scale = norm(fc) / v;
  for (int x = 0; x < 3; ++x)
    for (int y = 0; y < 3; ++y) {
      EXPECT_NEAR(st.of(PairLaw::lubrication)(x, y), lub(x, y), 1e-12 * scale);
      EXPECT_NEAR(st.of(PairLaw::contact)(x, y), con(x, y), 1e-12 * scale);
      EXPECT_NEAR(st.of(PairLaw::repulsion)(x, y), rep(x, y), 1e-12 * scale);
      EXPECT_EQ(st.of(PairLaw::repulsion)(x, y), st.of(PairLaw::repulsion)(y, x));  // central: symmetric
    }
  EXPECT_LT(norm(b.pair[0].force - (fh + fc + fr)), 1e-12 * norm(fc));
  // Compressive (P > 0), as the contact's.
  EXPECT_GT(-trace(st.of(PairLaw::repulsion)) / 3.0, 0.0);
  // Its part is among the laws that do not act through the fluid.
  const Mat3 nh = st.non_hydrodynamic();
  EXPECT_NEAR(nh(0, 0), con(0, 0) + rep(0, 0), 1e-12 * scale);
}

namespace {
// Two spheres (a and 1.4 a) along the vorticity axis of a (vanishing) shear, pushed apart by
// the repulsion through their Stokes drag alone (no lubrication, no contacts):
//   dh/dt = F0 exp(-h/lambda) (1/zeta_1 + 1/zeta_2),  zeta = 6 pi eta_f a_i,
// so exp(h/lambda) = exp(h0/lambda) + F0 t (1/zeta_1 + 1/zeta_2) / lambda. Returns the gap
// after time t and the closed form's.
std::pair<double, double> separation(Integrator integrator, double dt, double t) {
  SimulationSettings s = model_settings(FlowKind::shear, 1e-9, dt);
  s.integrator = integrator;
  s.overdamped.exact_springs = true;
  s.overdamped.tolerance = 1e-10;
  s.interactions.lubrication = false;
  s.interactions.contacts = false;
  s.interactions.repulsion = true;
  s.interactions.rep = {1e-5, 0.01, 0.1};
  const double a1 = kA, a2 = 1.4 * kA, h0 = 0.001;
  Particles p;
  p.add({0, 0, 0.5 * (a1 + a2 + h0)}, a1, 0, 1.0);
  p.add({0, 0, -0.5 * (a1 + a2 + h0)}, a2, 1, 1.0);
  Simulation sim(s, p, Box::triclinic(10, 10, 10));
  const long steps = std::lround(t / dt);
  for (long k = 0; k < steps; ++k) sim.step();
  const Particles q = in_id_order(sim.particles());
  const double gap = norm(sim.box().minimum_image(q.position[0], q.position[1])) - (a1 + a2);
  const RepulsionParams& r = s.interactions.rep;
  const double mobility = 1.0 / (6 * kPi * kEta * a1) + 1.0 / (6 * kPi * kEta * a2);
  const double exact = r.debye_length * std::log(std::exp(h0 / r.debye_length) +
                                                 r.f0 * mobility * double(steps) * dt / r.debye_length);
  return {gap, exact};
}
}  // namespace

TEST(Repulsion, BothIntegratorsSeparateTwoSpheresAsTheClosedFormDoes) {
  // The gap grows from 0.002 a to 4.3 lambda_D over t = 40,000 (the motion's time
  // lambda_D / (F0 (1/zeta_1 + 1/zeta_2)) is 550 at contact, longer as the force falls).
  // The inertialess step takes the force at the step's end (backward Euler): first order in
  // dt, 2.4e-5 off at dt = 2, twice that at dt = 4. Velocity-Verlet at dt = 0.05: inertia
  // lags by m / zeta = 0.56 against that time (St -> 0), 1.4e-5 off.
  const auto [od, od_exact] = separation(Integrator::overdamped, 2.0, 40000.0);
  EXPECT_GT(od_exact, 0.04);
  EXPECT_NEAR(od / od_exact, 1.0, 1e-3) << od << " " << od_exact;
  const auto [od4, od4_exact] = separation(Integrator::overdamped, 4.0, 40000.0);
  const double order = std::log2((od4_exact - od4) / (od_exact - od));
  EXPECT_NEAR(order, 1.0, 0.2) << od4 << " " << od4_exact;
  const auto [vv, vv_exact] = separation(Integrator::verlet, 0.05, 40000.0);
  EXPECT_NEAR(vv / vv_exact, 1.0, 1e-3) << vv << " " << vv_exact;
}

// A short dense run with a repulsion stronger than the flow's forces, in each integrator: it
// holds surfaces apart, so far fewer pairs touch than without it (measured: 9 against 425
// contacts over the samples with velocity-Verlet), and its stress part is compressive and
// resists the shear.
TEST(Repulsion, StrongRepulsionKeepsADenseSuspensionOutOfContact) {
  const PackingResult pk = packing(100, 0.50, 3);
  for (const Integrator integrator : {Integrator::verlet, Integrator::overdamped}) {
    const bool verlet = integrator == Integrator::verlet;
    SCOPED_TRACE(verlet ? "verlet" : "overdamped");
    auto run = [&](bool repulsion, int& contacts) {
      // Strain 0.2: Verlet 8000 steps at St 0.025; inertialess 200 at 1e-3 strain per step,
      // exact springs (the repulsion at the step's end), frictionless.
      SimulationSettings s = model_settings(FlowKind::shear, 0.05, verlet ? 5e-4 : 0.02);
      s.integrator = integrator;
      s.overdamped.exact_springs = true;
      if (!verlet) s.interactions.contact.mu = 0.0;
      s.interactions.repulsion = repulsion;
      s.interactions.rep = {0.5, 0.01, 0.1};  // F0 ~ 20 x the drag 6 pi eta_f a^2 g
      Simulation sim(s, pk.particles, pk.box);
      contacts = 0;
      Sample last;
      const int steps = verlet ? 8000 : 200;
      for (int k = 0; k < steps; ++k) {
        sim.step();
        if (k >= steps / 2 && k % (steps / 20) == 0) {
          last = sim.measure();
          contacts += int(last.contacts.contacts);
        }
      }
      return last;
    };
    int with = 0, without = 0;
    const Sample r = run(true, with);
    run(false, without);
    EXPECT_LT(with, without / 2) << with << " " << without;
    EXPECT_GT(-trace(r.stress.of(PairLaw::repulsion)) / 3.0, 0.0);
    EXPECT_GT(r.stress.of(PairLaw::repulsion)(0, 1), 0.0);
  }
}
