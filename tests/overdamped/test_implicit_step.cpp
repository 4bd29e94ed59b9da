// The inertialess step with exact implicit springs (overdamped.springs = "exact",
// sim/implicit_step.cpp): a steadily loaded contact carries its load at the paper's
// stiffness and at one 100x softer; the linearised springs ("implicit") do not; steps in
// which no pair interacts give the affine motion, exactly, in both spring modes.
#include <gtest/gtest.h>


#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/constants.hpp"
#include "config/config.hpp"
#include "config/derived.hpp"
#include "overdamped/stress_control.hpp"
#include "sim/runner.hpp"
#include "test_support.hpp"

using namespace rheodem;
using namespace rheodem::fixtures;

namespace {
// The compression axis of each flow (flow_observables.hpp's presets): on it two touching
// equal spheres are pressed together, n.E.n < 0.
Vec3 compression_axis(FlowKind k) {
  switch (k) {
    case FlowKind::shear: return Vec3{1, -1, 0} / std::sqrt(2.0);
    case FlowKind::biaxial: return {0, 0, 1};
    default: return {1, 0, 0};
  }
}

// Two equal spheres (a = 0.5) touching on the compression axis, eta_f 0.1, rate 0.001, dt
// 1 (the default strain per step, 1e-3). The contact force must equal the drag load: with
// zeta = 6 pi eta_f a, force balance on each sphere and no relative normal motion give
// F = -(zeta / 2) d n.E.n (frictional or not: friction acts tangentially). Returns the
// largest relative error of the contact force from step 5 to strain 0.02.
double loaded_contact_error(FlowKind flow, double mu, OverdampedScheme scheme, double k_n, bool exact) {
  SimulationSettings s = model_settings(flow, 0.001, 1.0);
  s.integrator = Integrator::overdamped;
  s.overdamped.scheme = scheme;
  s.overdamped.tolerance = 1e-6;
  s.overdamped.exact_springs = exact;
  s.interactions.contact = {k_n, k_n * 2 / 7.0, mu};
  const Vec3 n = compression_axis(flow);
  const double zeta = 6 * kPi * 0.1 * 0.5;
  const Mat3 E = symmetric_part(0.001 * preset_gradient(flow));
  const double load = -(zeta / 2) * dot(n, E * n);  // at d = 1
  Particles p;
  const double d = 1.0 - load / k_n;  // the steady overlap
  p.add(0.5 * d * n, 0.5, 0, 1.0);
  p.add(-0.5 * d * n, 0.5, 1, 1.0);
  Simulation sim(s, p, Box::triclinic(10, 10, 10));
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    sim.step();
    const Particles q = in_id_order(sim.particles());
    const Vec3 r = sim.box().minimum_image(q.position[0], q.position[1]);
    const double dist = norm(r);
    const Vec3 e = r / dist;
    const double expected = -(zeta / 2) * dist * dot(e, symmetric_part(sim.flow().gradient) * e);
    if (k >= 4) worst = std::max(worst, std::abs(k_n * (1.0 - dist) / expected - 1.0));
  }
  return worst;
}
}  // namespace

TEST(ImplicitStep, LoadedContactCarriesItsLoadAtThePapersStiffnessAndOneHundredTimesSofter) {
  // eta_f a g / k_n = 1e-9 (the paper's k_n = 50,000) and 1e-7.
  for (FlowKind flow : {FlowKind::shear, FlowKind::planar, FlowKind::uniaxial, FlowKind::biaxial})
    for (double mu : {0.0, 1.0})
      for (double k_n : {50000.0, 500.0}) {
        EXPECT_LT(loaded_contact_error(flow, mu, OverdampedScheme::midpoint, k_n, true), 0.01)
            << flow_name(flow) << " mu " << mu << " k_n " << k_n;
        // The Euler scheme: the hydrodynamics see the step's mean imposed flow, and its
        // normal lubrication the change of separation over the step (in shear a pair turning
        // at contact would otherwise seem to approach at h |U_t|^2 / 2r: 13 % off the load).
        EXPECT_LT(loaded_contact_error(flow, mu, OverdampedScheme::euler, k_n, true), 0.01)
            << flow_name(flow) << " mu " << mu << " k_n " << k_n;
      }
}

TEST(ImplicitStep, LinearisedSpringsOverloadAStiffContact) {
  // The linearised law predicts the overlap change from dt (U1 - U2) while the step moves
  // the pair by the exact affine map (differing by (g dt)^2 r / 2, a hundred equilibrium
  // overlaps at this stiffness): the contact force is far from its load.
  EXPECT_GT(loaded_contact_error(FlowKind::planar, 0.0, OverdampedScheme::midpoint, 50000.0, false), 10.0);
  EXPECT_GT(loaded_contact_error(FlowKind::shear, 0.0, OverdampedScheme::euler, 50000.0, false), 10.0);
}

TEST(ImplicitStep, APairLeavingTheLubricationRangeMovesAffinelyAfterwards) {
  // Radii 0.7 and 0.5, listed in that order, passing each other in shear: once out of
  // the lubrication range no pair acts, the force balance has a zero right-hand side, and
  // its solution is the affine motion (exactly: a zero right-hand side gives zero).
  for (bool exact : {false, true}) {
    SimulationSettings s = model_settings(FlowKind::shear, 0.001, 1.0);
    s.integrator = Integrator::overdamped;
    s.overdamped.exact_springs = exact;
    s.interactions.contact = {50000.0, 50000.0 * 2 / 7.0, 0.0};
    Particles p;
    p.add({-0.8, 0.15, 0.025}, 0.7, 1, 1.0);
    p.add({0.8, -0.15, -0.025}, 0.5, 0, 1.0);
    Simulation sim(s, p, Box::triclinic(10, 10, 10));
    while (sim.strain() < 11.0 - 1e-9) ASSERT_NO_THROW(sim.step()) << "exact " << exact << " strain " << sim.strain();
    const Particles q = in_id_order(sim.particles());
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(norm(q.velocity[i] - sim.flow().velocity(q.position[i])), 0.0);
      EXPECT_EQ(norm(q.angular_velocity[i] - sim.flow().angular_velocity), 0.0);
    }
  }
}

namespace {
// The inertialess integrator with exact springs at the paper's stiffness (k_n = 50,000),
// frictionless, in shear (eta_f 0.1, a 0.5 and lubrication as in the paper).
SimulationSettings exact_shear(double rate, double dt, OverdampedScheme scheme, double tolerance) {
  SimulationSettings s = model_settings(FlowKind::shear, rate, dt);
  s.integrator = Integrator::overdamped;
  s.overdamped.scheme = scheme;
  s.overdamped.tolerance = tolerance;
  s.overdamped.exact_springs = true;
  s.interactions.contact = {50000.0, 50000.0 * 2 / 7.0, 0.0};
  return s;
}

// Mean Newton iterations (linear solves) per step over steps 21-40 of shear at the paper's
// stiffness and rate (dt = 1, strain 1e-3 per step) of a dense frictionless packing
// (N = 100, phi = 0.55); every step must reach the tolerance.
double mean_newton_iterations(OverdampedScheme scheme) {
  const SimulationSettings s = exact_shear(0.001, 1.0, scheme, 1e-8);
  const PackingResult init = packing(100, 0.55, 1);
  Simulation sim(s, init.particles, init.box);
  int solves = 0;
  for (int k = 0; k < 40; ++k) {
    sim.step();
    EXPECT_LE(sim.last_newton_residuals().back(), 1e-8) << "step " << k + 1;
    if (k >= 20) solves += sim.last_solve().newton;
  }
  return solves / 20.0;
}
}  // namespace

TEST(ImplicitStep, NewtonIterationsConvergeInAFewSolvesOnADensePacking) {
  // The Jacobian (the contact stiffness at the trial's end, the state's contacts kept in
  // the first iterate) makes the iterations converge quadratically once the contacts
  // settle: about 4 solves per step for the midpoint, 2.5 for Euler (measured). Without
  // the state's contacts in the first iterate the midpoint took 11-12 (a contact the
  // guess opens is pressed 1e-4 deep by the first correction); a Jacobian whose errors
  // only let the iterations converge linearly, at a rate 0.5, would need 25 from 1e-1.
  EXPECT_LT(mean_newton_iterations(OverdampedScheme::midpoint), 6.0);
  EXPECT_LT(mean_newton_iterations(OverdampedScheme::euler), 4.5);
}

TEST(ImplicitStep, FrictionalNewtonCorrectionsMoveReversingContactsToTheStickingBranch) {
  // N = 100, phi = 0.55, mu = 1, the paper's stiffness and rate (strain 1e-3 per step),
  // steps 1-10 from the packing. A sliding contact's Newton linearisation offers no
  // resistance to more slip along its direction, so the plain correction reverses the slip
  // of several contacts per iterate (a half turn of their force); the line search then
  // keeps alpha ~ 1e-3 and the step is halved again and again. Measured: 178 linear solves
  // (8.3 sub-steps) per step with the plain Newton correction, 80 (5.6) with the contacts
  // whose linearised slip reverses moved to the sticking branch, 55 with also the stalled
  // solves cut short and sub-steps grown only after three in a row succeeded.
  SimulationSettings s = exact_shear(0.001, 1.0, OverdampedScheme::midpoint, 1e-6);
  s.interactions.contact.mu = 1.0;
  const PackingResult init = packing(100, 0.55, 1);
  Simulation sim(s, init.particles, init.box);
  int solves = 0;
  for (int k = 0; k < 10; ++k) {
    sim.step();
    EXPECT_LE(sim.last_newton_residuals().back(), 1e-6) << "step " << k + 1;
    solves += sim.last_newton_solves();
  }
  EXPECT_LT(solves / 10.0, 125.0);
  // Every contact within its Coulomb limit at the end.
  const ContactParams& cp = sim.settings().interactions.contact;
  for_each_listed_pair(sim.box(), sim.particles(), sim.neighbours().pairs(), [&](const PairGeometry& g) {
    if (!g.touching()) return;
    EXPECT_LE(cp.k_t * norm(sim.history().spring[std::size_t(g.q)]), (1.0 + 1e-9) * cp.mu * cp.k_n * (-g.gap));
  });
}

namespace {
struct RunEnd {
  Particles p;  // in id order
  Box box = Box::triclinic(1, 1, 1);
  double shear_stress = 0.0;
};

// Shear at the paper's stiffness and rate of a dense frictionless packing (N = 100,
// phi = 0.55) to strain 0.02 at `strain_step` per step, without sub-steps.
RunEnd dense_shear(double strain_step, OverdampedScheme scheme, double mu = 0.0) {
  SimulationSettings s = exact_shear(0.001, strain_step / 0.001, scheme, 1e-10);
  s.overdamped.max_displacement = 0.0;
  s.interactions.contact.mu = mu;
  const PackingResult init = packing(100, 0.55, 1);
  Simulation sim(s, init.particles, init.box);
  const long steps = std::lround(0.02 / strain_step);
  for (long k = 0; k < steps; ++k) sim.step();
  RunEnd e;
  e.p = in_id_order(sim.particles());
  e.box = sim.box();
  e.shear_stress = sim.measure().stress.total()(0, 1);
  return e;
}

double rms_distance(const RunEnd& a, const RunEnd& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.p.size(); ++i) s += norm2(b.box.minimum_image(a.p.position[i], b.p.position[i]));
  return std::sqrt(s / double(a.p.size()));
}
}  // namespace

TEST(ImplicitStep, WithContactsBothSchemesAreFirstOrderAndTheDefaultStepIsWithinOnePercent) {
  // Against a reference at 1e-5 strain per step (100x below the default): the positions'
  // error halves with the step in both schemes. With contacts the midpoint scheme is first
  // order too: the contact forces are those at the step's end (backward Euler, which a
  // contact relaxing in 6 pi eta_f a / k_n = 2e-5 of a unit of time needs to be stable).
  // Measured: midpoint 9.4e-5 / 4.5e-5 at 1e-3 / 5e-4, Euler 2.4e-4 / 1.1e-4; the shear
  // stress at the default step 0.14 % (midpoint) and 0.31 % (Euler) off.
  for (OverdampedScheme scheme : {OverdampedScheme::midpoint, OverdampedScheme::euler}) {
    const RunEnd ref = dense_shear(1e-5, scheme);
    const RunEnd coarse = dense_shear(1e-3, scheme), fine = dense_shear(5e-4, scheme);
    const double ratio = rms_distance(coarse, ref) / rms_distance(fine, ref);
    EXPECT_GT(ratio, 1.6) << int(scheme);
    EXPECT_LT(ratio, 2.6) << int(scheme);
    EXPECT_LT(std::abs(coarse.shear_stress / ref.shear_stress - 1.0), 0.01) << int(scheme);
  }
}

TEST(ImplicitStep, WithFrictionTheDefaultStepsStressIsWithinOnePercentOfTheConverged) {
  // The same packing with mu = 1 (midpoint, the default scheme), against 1e-5 strain per
  // step; 2e-5 per step is within 7e-6 of it in the positions and 1e-5 in the stress, so
  // the reference has converged. The shear stress at the default 1e-3 per step is 0.08 %
  // off (measured). The positions, unlike the frictionless ones, do not converge with the
  // step between 1e-3 and 3e-5: RMS 1.9-3.2e-4 at every step in that range (median per
  // particle 2.5-2.9e-4), then 7e-6 at 2e-5, unsplit steps at 5e-5 and 3e-5 included: most
  // of it is the packing's overlaps relaxing in the first step, the rest discrete stick,
  // slide and contact events at the 1e-5 level (README); so only the stress is held here.
  const RunEnd ref = dense_shear(1e-5, OverdampedScheme::midpoint, 1.0);
  const RunEnd coarse = dense_shear(1e-3, OverdampedScheme::midpoint, 1.0);
  EXPECT_LT(std::abs(coarse.shear_stress / ref.shear_stress - 1.0), 0.01);
  EXPECT_GT(ref.shear_stress, 0.0);
}

TEST(ImplicitStep, AFailedSubStepHalvesTheSubStepItsBoundSet) {
  // Under the frictional bound a step of 1e-3 strain is 16 sub-steps of 6.25e-5; each
  // failure must halve that sub-step (32, 64, ... of the span), not divide the span by
  // 2^failures, which retries the same failing sub-step until 2^failures passes 16.
  EXPECT_EQ(substeps_after_failures(16, 0), 16);
  EXPECT_EQ(substeps_after_failures(16, 1), 32);
  EXPECT_EQ(substeps_after_failures(16, 3), 128);
  EXPECT_EQ(substeps_after_failures(1, 2), 4);  // no bound: halving the step itself
}

TEST(ImplicitStep, FrictionalStepsAreSplitIntoSubStepsOfTheirStrainBound) {
  // overdamped.friction_strain_step (scheme.hpp): with friction a step of 1e-3 strain is
  // taken as 1e-3 / 2.5e-4 = 4 equal sub-steps, each the step the integrator takes at 2.5e-4
  // strain per step; so 5 steps of the one and 20 of the other end at the same state (to
  // the Newton tolerance, 1e-10 here, times the contacts' sensitivity). N = 60, phi = 0.45,
  // mu = 1, the paper's stiffness and rate.
  const PackingResult init = packing(60, 0.45, 2);
  auto run = [&](double dt, double bound, int steps, int* substeps) {
    SimulationSettings s = exact_shear(0.001, dt, OverdampedScheme::midpoint, 1e-10);
    s.overdamped.max_displacement = 0.0;
    s.interactions.contact.mu = 1.0;
    s.overdamped.friction_strain_step = bound;
    Simulation sim(s, init.particles, init.box);
    for (int k = 0; k < steps; ++k) {
      sim.step();
      if (substeps) *substeps = std::min(*substeps, sim.last_substeps());
    }
    RunEnd e;
    e.p = in_id_order(sim.particles());
    e.box = sim.box();
    e.shear_stress = sim.measure().stress.total()(0, 1);
    return e;
  };
  int fewest = 1 << 20, unbounded = 1 << 20;
  const RunEnd split = run(1.0, 2.5e-4, 5, &fewest);
  const RunEnd fine = run(0.25, 0.0, 20, nullptr);
  const RunEnd whole = run(1.0, 0.0, 5, &unbounded);
  EXPECT_EQ(fewest, 4);
  EXPECT_EQ(unbounded, 1);  // without the bound (or without friction) whole steps
  EXPECT_LT(rms_distance(split, fine), 1e-9);
  EXPECT_NEAR(split.shear_stress, fine.shear_stress, 1e-6 * std::abs(fine.shear_stress));
  EXPECT_GT(rms_distance(split, whole), 1e3 * rms_distance(split, fine));  // the bound changed the run
}

namespace {
// Shear stress and sliding fraction at strains 0.05 and 0.1 of a run of `text` (the paper's
// parameters with N = 200, phi = 0.45, mu = 1, seed 1, plus the integrator's keys), from
// the configuration as a run makes it.
std::vector<std::pair<double, double>> frictional_rows(const std::string& text) {
  const Config c = parse_config("[system]\nN = 200\nphi = 0.45\nseed = 1\n[contacts]\nmu = 1.0\n" + text,
                                "case.toml", {});
  const DerivedNumbers d = derive(c);
  EXPECT_TRUE(d.problems.empty());
  const InitialState init = make_initial_state(c, 0);
  Simulation sim(simulation_settings(c, d.dt), init.particles, init.box);
  std::vector<std::pair<double, double>> rows;
  for (double target : {0.05, 0.1}) {
    while (sim.strain() < target - 1e-9) sim.step();
    const Sample m = sim.measure();
    rows.emplace_back(m.stress.total()(0, 1), m.contacts.sliding_fraction);
  }
  return rows;
}
}  // namespace

TEST(ImplicitStep, WithFrictionWholeStepsAndTheBoundedSubStepsFollowVelocityVerlet) {
  // From one packing at the paper's stiffness and rate, strain 0.05 and 0.1: the default
  // frictional sub-steps (6.25e-5 strain) and whole steps of 1e-3 alike give
  // velocity-Verlet's (St 2.5e-3) shear stress within 0.5 % (measured 0.10 % and 0.04 %,
  // 0.10 % and 0.01 %; inertia at St 2.5e-3 and the step leave a few 0.1 % between the two at
  // N = 1000) and its sliding contacts (0.357 and 0.421; whole steps 0.429 and 0.421). Whole
  // steps test the midpoint's contacts that its predictor opens: when they forgot their
  // springs (overdamped/spring_growth.hpp), nearly every contact stuck (sliding fraction 0
  // and 0.06, the stress 3.2 % and 4.6 % low).
  const auto verlet = frictional_rows("[run]\nintegrator = \"verlet\"\n");
  const std::string exact = "[run]\nintegrator = \"overdamped\"\n[overdamped]\nsprings = \"exact\"\n";
  const auto bounded = frictional_rows(exact);
  const auto whole = frictional_rows(exact + "friction_strain_step = 0.0\n");
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(bounded[k].first / verlet[k].first, 1.0, 0.005) << k;
    EXPECT_GT(bounded[k].second, 0.8 * verlet[k].second) << k;
    EXPECT_NEAR(whole[k].first / verlet[k].first, 1.0, 0.005) << k;
    EXPECT_GT(whole[k].second, 0.8 * verlet[k].second) << k;
  }
}

TEST(ImplicitStep, StressControlHoldsItsTargetAtEveryStepAtThePapersStiffness) {
  // flow.control = "stress" with exact springs: each step's rate is the one whose end (the
  // state measure() reads) has the target stress, to overdamped.tolerance; so is the
  // initial state (its velocities balance its own contact forces). The linearised springs
  // drifted to 1.6-2.4x the target by strain 0.5 at this stiffness (issue text); here
  // N = 100, phi = 0.50, mu = 0, the paper's eta_f, a and k_n, sigma_xy = 0.01.
  for (OverdampedScheme scheme : {OverdampedScheme::midpoint, OverdampedScheme::euler}) {
    SimulationSettings s = exact_shear(0.01, 0.1, scheme, 1e-8);
    s.control.control = FlowControl::stress;
    s.control.value = 0.01;
    s.control.flow = s.flow;
    s.control.unit_strain_rate = symmetric_part(s.gradient);
    s.strain_step = 1e-3;
    const PackingResult init = packing(100, 0.50, 3);
    Simulation sim(s, init.particles, init.box);
    double worst = std::abs(controlled_scalar(s.control, sim.measure().stress.total()) / 0.01 - 1.0);
    for (int k = 0; k < 30; ++k) {
      sim.step();
      worst = std::max(worst, std::abs(controlled_scalar(s.control, sim.measure().stress.total()) / 0.01 - 1.0));
    }
    EXPECT_LT(worst, 1e-7) << int(scheme);
    EXPECT_GT(sim.strain(), 0.02) << int(scheme);  // it flowed
  }
}
