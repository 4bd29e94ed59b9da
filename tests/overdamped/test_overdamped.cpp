// The inertialess integrator (run.integrator = "overdamped"): two spheres against the
// closed-form inversion of their resistance and its ODE (first and second order in dt),
// implicit contact springs against the linearised contact law, the solved velocities
// balancing every force of the explicit pair loop, the dilute limit (affine motion and the
// Einstein stress) for every flow, and bit-identical restarts.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <random>

#include "box/matrix_exponential.hpp"
#include "core/constants.hpp"
#include "forces/contact.hpp"
#include "forces/lubrication_coefficients.hpp"
#include "observables/flow_observables.hpp"
#include "box/boundaries.hpp"
#include "overdamped/contact_resistance.hpp"
#include "test_support.hpp"

using namespace rheodem;
using namespace rheodem::fixtures;

namespace {
SimulationSettings overdamped(FlowKind k, double rate, double dt, OverdampedScheme scheme,
                              SolverKind solver = SolverKind::pcg) {
  SimulationSettings s = model_settings(k, rate, dt);
  s.integrator = Integrator::overdamped;
  s.overdamped.scheme = scheme;
  s.overdamped.solver = solver;
  s.overdamped.tolerance = 1e-12;
  return s;
}

// Two spheres on the compressional (x) axis of planar extension (flow.hpp: diag(-1, 1, 0)), symmetric about the
// stagnation point: they stay on the axis and approach with d' = w(d), where the force
// balance -zeta_k (U_k - U_inf) -+ eta XA w = 0 gives w = w_inf / (1 + eta XA (1/zeta_1 +
// 1/zeta_2)), w_inf = -g d.
struct PairCase {
  double a1 = 0.5, a2 = 0.7, gap = 0.02, rate = 0.1;
  LubricationParams lub{0.1, 0.025, 0.0005};
  double approach_speed(double d) const {
    const LubricationCoefficients c = lubrication_coefficients(a1, a2);
    const double xa = lub.eta_f * lubrication_scalars(d - a1 - a2, c, lub).xa;
    const double z1 = 6.0 * kPi * lub.eta_f * a1, z2 = 6.0 * kPi * lub.eta_f * a2;
    return -rate * d / (1.0 + xa * (1.0 / z1 + 1.0 / z2));
  }
  // d(t) by RK4 with fine steps.
  double separation_at(double t) const {
    double d = a1 + a2 + gap;
    const int n = 200000;
    const double h = t / n;
    for (int k = 0; k < n; ++k) {
      const double k1 = approach_speed(d), k2 = approach_speed(d + 0.5 * h * k1),
                   k3 = approach_speed(d + 0.5 * h * k2), k4 = approach_speed(d + h * k3);
      d += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return d;
  }
  Simulation make(double dt, OverdampedScheme scheme) const {
    Particles p;
    const double d = a1 + a2 + gap;
    // Centre of resistance on the stagnation point (zeta_1 x_1 + zeta_2 x_2 = 0).
    p.add({d * a2 / (a1 + a2), 0, 0}, a1, 0, 1.0);
    p.add({-d * a1 / (a1 + a2), 0, 0}, a2, 1, 1.0);
    SimulationSettings s = overdamped(FlowKind::planar, rate, dt, scheme);
    s.interactions.lub = lub;
    s.interactions.eta_f = lub.eta_f;
    return Simulation(s, p, Box::triclinic(12, 12, 12));
  }
};
}  // namespace

TEST(Overdamped, TwoSpheresMoveAsTheClosedFormInversionOfTheirResistance) {
  const PairCase c;
  const Simulation sim = c.make(1e-3, OverdampedScheme::euler);
  const Particles& p = sim.particles();
  const double w = p.velocity[0].x - p.velocity[1].x;
  EXPECT_NEAR(w / c.approach_speed(c.a1 + c.a2 + c.gap), 1.0, 1e-10);
  // Lubrication slows the approach well below the affine one (the test has teeth).
  EXPECT_LT(w / (-c.rate * (c.a1 + c.a2 + c.gap)), 0.2);
  // Off the axis nothing moves: the imposed flow vanishes there and no force acts.
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(p.velocity[i].y, 0.0, 1e-13);
    EXPECT_NEAR(p.velocity[i].z, 0.0, 1e-13);
    EXPECT_NEAR(norm(p.angular_velocity[i]), 0.0, 1e-13);
  }
}

TEST(Overdamped, EulerIsFirstOrderAndMidpointSecondOrderInTheStep) {
  const PairCase c;
  const double t_end = 4.0;  // strain 0.4: the gap closes from 0.02 to about 0.005
  const double exact = c.separation_at(t_end);
  ASSERT_LT(exact - c.a1 - c.a2, 0.6 * c.gap);
  auto error = [&](double dt, OverdampedScheme scheme) {
    Simulation sim = c.make(dt, scheme);
    const long steps = std::lround(t_end / dt);
    for (long k = 0; k < steps; ++k) sim.step();
    const Particles p = in_id_order(sim.particles());
    return std::abs(norm(sim.box().minimum_image(p.position[0], p.position[1])) - exact);
  };
  const double e1 = error(0.04, OverdampedScheme::euler), e2 = error(0.02, OverdampedScheme::euler);
  EXPECT_NEAR(e1 / e2, 2.0, 0.2);
  const double m1 = error(0.08, OverdampedScheme::midpoint), m2 = error(0.04, OverdampedScheme::midpoint);
  EXPECT_NEAR(m1 / m2, 4.0, 0.5);
  EXPECT_LT(m2, 0.05 * e2);
}

TEST(Overdamped, ImplicitContactBlockIsTheLinearisedContactLawOverAStep) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 1.0);
  const ContactParams cp{2000.0, 2000.0 * 2 / 7.0, 1.0};
  const double dt = 1e-7;
  for (int trial = 0; trial < 20; ++trial) {
    Vec3 n{g(rng), g(rng), g(rng)};
    n = n / norm(n);
    PairKinematics k;
    k.a1 = trial % 2 ? 0.7 : 0.5;
    k.a2 = 0.5;
    const double delta = 1e-3;
    k.r = (k.a1 + k.a2 - delta) * n;
    k.U1 = {g(rng), g(rng), g(rng)};
    k.U2 = {g(rng), g(rng), g(rng)};
    k.W1 = {g(rng), g(rng), g(rng)};
    k.W2 = {g(rng), g(rng), g(rng)};
    Vec3 spring{g(rng), g(rng), g(rng)};
    spring = 1e-5 * (spring - dot(spring, n) * n);  // well inside the Coulomb cone
    const ContactResult before = contact_force(k, spring, 0.0, cp);
    // One step: the spring grows with the slip, the pair moves with its velocities.
    const ContactResult grown = contact_force(k, spring, dt, cp);
    PairKinematics k1 = k;
    k1.r = k.r + dt * (k.U1 - k.U2);
    const ContactResult after = contact_force(k1, grown.spring, 0.0, cp);
    ASSERT_FALSE(after.sliding);
    const PairForce law = pair_resistance_force(k, n, implicit_contact_scalars(k.a1, k.a2, delta, spring, dt, cp), 1.0);
    const Vec3 dF = after.force.force1 - before.force.force1;
    const Vec3 dG1 = after.force.torque1 - before.force.torque1;
    const Vec3 dG2 = after.force.torque2 - before.force.torque2;
    // Left out: the rotation of n over the step (relative size overlap / a, spring / a).
    EXPECT_LT(norm(dF - law.force1), 3e-3 * norm(dF)) << trial;
    EXPECT_LT(norm(dG1 - law.torque1), 3e-3 * norm(dG1)) << trial;
    EXPECT_LT(norm(dG2 - law.torque2), 3e-3 * norm(dG2)) << trial;
  }
  // A contact at the Coulomb limit keeps only its normal stiffness.
  const Vec3 capped{cp.mu * cp.k_n * 1e-3 / cp.k_t, 0, 0};
  const LubricationScalars s = implicit_contact_scalars(0.5, 0.5, 1e-3, capped, dt, cp);
  EXPECT_EQ(s.ya, 0.0);
  EXPECT_EQ(s.yc11, 0.0);
  EXPECT_DOUBLE_EQ(s.xa, dt * cp.k_n);
}

TEST(Overdamped, SolvedVelocitiesBalanceEveryForceOfThePairLoop) {
  // Explicit springs: the balance is exact at the state itself, so the total force and
  // torque the explicit pair loop finds at the solved velocities (drag + lubrication +
  // contacts) is zero to the solver's tolerance.
  // With contact dashpots (in the matrix there, in the pair loop's contact law here) too.
  const PackingResult init = packing(150, 0.55, 3);
  for (SolverKind solver : {SolverKind::pcg, SolverKind::cholmod})
    for (bool dashpots : {false, true}) {
    SimulationSettings s = overdamped(FlowKind::shear, 0.05, 1e-3, OverdampedScheme::euler, solver);
    s.overdamped.implicit_springs = false;
    if (dashpots) s.interactions.contact.gamma_n = 2.0, s.interactions.contact.gamma_t = 0.7;
    Simulation sim(s, init.particles, init.box);
    for (int k = 0; k < 20; ++k) sim.step();
    const Particles& p = sim.particles();
    double worst = 0.0, drag = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      worst = std::max(worst, norm(p.force[i]) / p.radius[i] + norm(p.torque[i]) / (p.radius[i] * p.radius[i]));
      drag = std::max(drag, 6.0 * kPi * 0.1 * norm(p.velocity[i] - sim.flow().velocity(p.position[i])));
    }
    int touching = 0;
    for (auto t : sim.history().touching) touching += t;
    EXPECT_GT(touching, 20);
    EXPECT_GT(drag, 0.0);
    EXPECT_LT(worst, 1e-8 * drag);
  }
}

TEST(Overdamped, DiluteLimitFollowsTheAffineFlowWithTheEinsteinStressForEveryFlow) {
  for (FlowKind kind : {FlowKind::shear, FlowKind::planar, FlowKind::uniaxial, FlowKind::biaxial}) {
    for (OverdampedScheme scheme : {OverdampedScheme::euler, OverdampedScheme::midpoint}) {
      const PackingResult init = packing(200, 0.2, 5);
      SimulationSettings s = overdamped(kind, 0.2, 0.02, scheme);
      s.interactions.lubrication = false;
      s.interactions.contacts = false;
      Simulation sim(s, init.particles, init.box);
      while (sim.strain() < 0.6 - 1e-9) sim.step();
      const Mat3 d = matrix_exponential(sim.strain() * s.gradient);
      const Particles now = in_id_order(sim.particles());
      double worst = 0.0;
      for (std::size_t i = 0; i < now.size(); ++i)
        worst = std::max(worst, norm(sim.box().minimum_image(now.position[i], d * init.particles.position[i])));
      EXPECT_LT(worst, 1e-10) << flow_name(kind);
      const Sample m = sim.measure();
      EXPECT_NEAR(m.flow.viscosity / (1.0 + 2.5 * 0.2) / newtonian_trouton(kind), 1.0, 1e-6) << flow_name(kind);
    }
  }
}

TEST(Overdamped, RestartIsBitIdenticalForEverySchemeAndSolver) {
  const PackingResult init = packing(150, 0.55, 7);
  for (OverdampedScheme scheme : {OverdampedScheme::euler, OverdampedScheme::midpoint})
    for (SolverKind solver : {SolverKind::pcg, SolverKind::cholmod}) {
      SimulationSettings s = overdamped(FlowKind::shear, 0.05, 0.02, scheme, solver);
      s.overdamped.tolerance = 1e-8;
      Simulation warm(s, init.particles, init.box);
      for (int k = 0; k < 20; ++k) warm.step();
      // From here on some steps split into sub-steps (the first one certainly does).
      double fastest = 0.0;
      for (std::size_t i = 0; i < warm.particles().size(); ++i)
        fastest = std::max(fastest, norm(warm.particles().velocity[i] - warm.flow().velocity(warm.particles().position[i])));
      s.overdamped.max_displacement = 0.7 * fastest * s.dt;
      const SimulationSnapshot start = warm.snapshot();
      Simulation a(s, start), half(s, start);
      int split = 0;
      for (int k = 0; k < 30; ++k) {
        a.step();
        split += a.last_substeps() > 1;
        if (k < 15) half.step();
      }
      EXPECT_GT(split, 0);
      Simulation b(s, half.snapshot());
      for (int k = 0; k < 15; ++k) b.step();
      const SimulationSnapshot x = a.snapshot(), y = b.snapshot();
      ASSERT_EQ(x.contacts.size(), y.contacts.size());
      EXPECT_GT(x.contacts.size(), 20u);
      for (std::size_t i = 0; i < x.particles.size(); ++i) {
        ASSERT_EQ(x.particles.position[i].x, y.particles.position[i].x);
        ASSERT_EQ(x.particles.velocity[i].y, y.particles.velocity[i].y);
        ASSERT_EQ(x.particles.angular_velocity[i].z, y.particles.angular_velocity[i].z);
      }
      for (std::size_t c = 0; c < x.contacts.size(); ++c) ASSERT_EQ(x.contacts[c].spring.x, y.contacts[c].spring.x);
      const Sample sa = a.measure(), sb = b.measure();
      EXPECT_EQ(sa.stress.total()(0, 1), sb.stress.total()(0, 1));
    }
}

TEST(Overdamped, ResultsAreBitIdenticalForAnyThreadCount) {
  const PackingResult init = packing(150, 0.55, 8);
  const SimulationSettings s = overdamped(FlowKind::uniaxial, 0.05, 0.02, OverdampedScheme::midpoint);
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Simulation sim(s, init.particles, init.box);
    for (int k = 0; k < 20; ++k) sim.step();
    return sim.snapshot();
  };
  const SimulationSnapshot a = run(1), b = run(2);
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.position[i].x, b.particles.position[i].x);
    ASSERT_EQ(a.particles.velocity[i].y, b.particles.velocity[i].y);
  }
}

TEST(Overdamped, RemappingCellFollowsTheSameTrajectoryAsADeformingCell) {
  // As for velocity-Verlet (test_kraynik_reinelt.cpp): interacting particles from one
  // rotated start, one run remapping (Kraynik-Reinelt), one in the plainly deforming cell
  // of the same lattice. Remaps, re-sorts and list rebuilds must change nothing but
  // rounding (here also the solver's, at tolerance 1e-10); a lost pair, a dropped spring
  // or a velocity taken in the wrong frame differs by 1e-3 or more.
  for (FlowKind flow : {FlowKind::planar, FlowKind::uniaxial}) {
    const Boundaries b = flow == FlowKind::planar ? Boundaries::kraynik_reinelt : Boundaries::generalised_kraynik_reinelt;
    const auto init = packing_in(*required_cell_shape(b, preset_gradient(flow)), 300, 0.3, 3);
    SimulationSettings remapping = overdamped(flow, 0.5, 5e-3, OverdampedScheme::midpoint);
    remapping.overdamped.tolerance = 1e-10;
    remapping.boundaries = b;
    SimulationSettings deforming = remapping;
    deforming.boundaries = Boundaries::deforming;
    Simulation kr(remapping, init.particles, init.box);
    Simulation plain(deforming, init.particles, init.box);
    const int remaps = step_side_by_side(kr, plain, 0.5);
    EXPECT_GE(remaps, 2) << flow_name(flow);
    const RunDifference d = run_difference(kr, plain);
    const double dx = d.dx;
    int touching = 0;
    for (auto t : kr.history().touching) touching += t;
    EXPECT_GT(touching, 10) << flow_name(flow);
    std::printf("%s: %d remaps, %d contacts, dx %.2g\n", flow_name(flow), remaps, touching, dx);
    EXPECT_LT(d.dx, 1e-8) << flow_name(flow);
    EXPECT_LT(d.dv, 1e-6 * d.vmax) << flow_name(flow);
    const Sample ma = kr.measure(), mc = plain.measure();
    EXPECT_NEAR(ma.flow.viscosity, mc.flow.viscosity, 1e-6 * std::abs(mc.flow.viscosity)) << flow_name(flow);
  }
}

TEST(Overdamped, ProtocolSegmentsAndOscillationsRunWithoutInertia) {
  // Dilute (no pair forces): the velocities are the imposed flow's at every step, through
  // a change of flow and an oscillation whose gradient varies within each step, and the
  // stress is Einstein's in phase with the rate.
  const PackingResult init = packing(200, 0.2, 5);
  SimulationSettings s = overdamped(FlowKind::shear, 0.2, 0.01, OverdampedScheme::midpoint);
  s.interactions.lubrication = false;
  s.interactions.contacts = false;
  Segment steady;
  steady.flow = FlowKind::shear;
  steady.gradient = preset_gradient(FlowKind::shear);
  steady.rate = 0.2;
  steady.strain = 0.2;
  steady.boundaries = Boundaries::lees_edwards;
  Segment osc = steady;
  osc.oscillatory = true;
  osc.amplitude = 0.05;
  osc.frequency = 4.0;
  osc.rate = osc.amplitude * osc.frequency;        // peak rate 0.2
  osc.strain = osc.rate * 2.0 * kPi / osc.frequency;  // one cycle
  s.protocol = {steady, osc};
  Simulation sim(s, init.particles, init.box);
  double worst = 0.0, speed = 0.0, worst_eta = 0.0;
  while (sim.steps() < sim.segment_begins().back()) {
    sim.step();
    const Particles& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      worst = std::max(worst, norm(p.velocity[i] - sim.flow().velocity(p.position[i])));
      speed = std::max(speed, norm(sim.flow().velocity(p.position[i])));
    }
    const Sample m = sim.measure();
    // eta_rel = stress / (eta_f gamma0 omega): Einstein times rate / peak rate.
    const double expected = (1.0 + 2.5 * 0.2) * m.rate / 0.2;
    worst_eta = std::max(worst_eta, std::abs(m.flow.viscosity - expected));
  }
  EXPECT_EQ(sim.segment(), 1);
  EXPECT_LT(worst, 1e-10 * speed);
  EXPECT_LT(worst_eta, 1e-6);
}

namespace {
// Two pressed spheres on the vorticity axis of a shear flow (no imposed relative motion),
// without friction, with an optional normal dashpot gamma_n: the overlap obeys
// d delta/dt = -lambda delta with lambda = k_n m / (1 + (eta_f XA(h_min) + gamma_n) m),
// m = 1/zeta_1 + 1/zeta_2.
struct PressedSpheres {
  double a = 0.5, k_n = 2000.0, eta = 0.1, delta0 = 0.01;
  LubricationParams lub{eta, 0.025, 0.0005};
  double xa = eta * lubrication_scalars(-delta0, lubrication_coefficients(a, a), lub).xa;
  double m = 2.0 / (6.0 * kPi * eta * a);
  double lambda(double gamma_n) const { return k_n * m / (1.0 + (xa + gamma_n) * m); }
  // The overlap after each of `steps` steps of length dt.
  std::vector<double> overlaps(double dt, OverdampedScheme scheme, bool implicit, int steps,
                               double gamma_n = 0.0) const {
    Particles p;
    p.add({0, 0, a - 0.5 * delta0}, a, 0, 1.0);
    p.add({0, 0, -a + 0.5 * delta0}, a, 1, 1.0);
    SimulationSettings s = overdamped(FlowKind::shear, 1e-3, dt, scheme);
    s.interactions.contact = {k_n, 0.0, 0.0, gamma_n, 0.0};
    s.interactions.lub = lub;
    s.overdamped.implicit_springs = implicit;
    s.max_overlap = 1.0;
    Simulation sim(s, p, Box::triclinic(10, 10, 10));
    std::vector<double> out;
    for (int k = 0; k < steps; ++k) {
      sim.step();
      const Particles q = in_id_order(sim.particles());
      out.push_back(2 * a - norm(sim.box().minimum_image(q.position[0], q.position[1])));
    }
    return out;
  }
};
}  // namespace

TEST(Overdamped, ImplicitSpringsRelaxAStiffContactByBackwardEulerInBothSchemes) {
  // PressedSpheres without a dashpot. With the springs implicit both schemes take backward
  // Euler steps, delta -> delta / (1 + lambda dt), stable however stiff; explicit springs
  // (delta -> delta (1 - lambda dt)) blow up.
  const PressedSpheres c;
  const double lambda = c.lambda(0.0);
  const double dt = 50.0 / lambda;
  for (OverdampedScheme scheme : {OverdampedScheme::euler, OverdampedScheme::midpoint}) {
    const std::vector<double> d = c.overlaps(dt, scheme, true, 3);
    double expected = c.delta0;
    for (int k = 0; k < 3; ++k) {
      expected /= 1.0 + lambda * dt;
      EXPECT_NEAR(d[k] / expected, 1.0, 1e-9) << "step " << k;
    }
  }
  // Explicit: one step overshoots to a gap of 49 times the overlap.
  const std::vector<double> d = c.overlaps(dt, OverdampedScheme::euler, false, 1);
  EXPECT_NEAR(d[0] / (c.delta0 * (1.0 - lambda * dt)), 1.0, 1e-9);
}

TEST(Overdamped, ContactDashpotsSlowTheRelaxationSoExplicitSpringsTakeLongerSteps) {
  // PressedSpheres with a normal dashpot. At a step where the spring alone would overshoot
  // 49-fold (lambda(0) dt = 50), a dashpot giving lambda dt = 0.5 makes the explicit Euler
  // step delta -> delta (1 - lambda dt) = delta / 2; implicit springs take
  // delta / (1 + lambda dt) in both schemes.
  const PressedSpheres c;
  const double dt = 50.0 / c.lambda(0.0);
  const double gamma_n = (100.0 * (1.0 + c.xa * c.m) - 1.0) / c.m - c.xa;
  const double lambda = c.lambda(gamma_n);
  ASSERT_NEAR(lambda * dt, 0.5, 1e-12);
  EXPECT_NEAR(c.overlaps(dt, OverdampedScheme::euler, false, 1, gamma_n)[0] / (0.5 * c.delta0), 1.0, 1e-9);
  for (OverdampedScheme scheme : {OverdampedScheme::euler, OverdampedScheme::midpoint})
    EXPECT_NEAR(c.overlaps(dt, scheme, true, 1, gamma_n)[0] / (c.delta0 / (1.0 + lambda * dt)), 1.0, 1e-9);
}

TEST(Overdamped, SubStepsFollowTheLargestDisplacementAndApproachTheFinerStep) {
  // Two approaching spheres (as above), Euler at a long step: with max_displacement set,
  // a step splits into sub-steps (the first into ceil(max |V - V_inf| dt /
  // max_displacement), the speeds falling as the spheres slow down), so the error falls
  // towards that of the shorter step, and the run's step grid (and time) is unchanged.
  const PairCase c;
  const double t_end = 4.0, exact = c.separation_at(t_end), dt = 0.08;
  auto run = [&](double step, double max_displacement, int* first) {
    Simulation plain = c.make(step, OverdampedScheme::euler);
    SimulationSettings s = plain.settings();
    s.overdamped.max_displacement = max_displacement;
    Simulation sim(s, plain.snapshot());
    const long steps = std::lround(t_end / step);
    for (long k = 0; k < steps; ++k) {
      sim.step();
      if (first && k == 0) *first = sim.last_substeps();
    }
    EXPECT_NEAR(sim.time(), t_end, 1e-12);
    const Particles q = in_id_order(sim.particles());
    return std::abs(norm(sim.box().minimum_image(q.position[0], q.position[1])) - exact);
  };
  // Relative to the flow the spheres lag it: |V - V_inf| is largest for the small sphere.
  const Simulation start = c.make(dt, OverdampedScheme::euler);
  double fastest = 0.0;
  for (std::size_t i = 0; i < 2; ++i)
    fastest = std::max(fastest, norm(start.particles().velocity[i] -
                                     start.flow().velocity(start.particles().position[i])));
  const double limit = fastest * dt / 7.5;  // 8 sub-steps
  int first = 0;
  const double coarse = run(dt, 0.0, nullptr), fine = run(dt / 8, 0.0, nullptr), split = run(dt, limit, &first);
  EXPECT_EQ(first, 8);
  EXPECT_LT(split, 0.5 * coarse);
  EXPECT_LT(split, 2.0 * fine);
}
