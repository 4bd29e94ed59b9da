// Rolling resistance (forces/rolling_resistance.hpp), a pair law with a history of its own:
// the law against its closed form (direction, couple, limit, no work in co-rotation), the
// pair loop (scalar and SIMD stages) against the law, its spring carried through list
// rebuilds and checkpoints and forgotten when the contact opens, and both integrators
// against the exact relaxation of a preloaded rolling spring between two touching spheres.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/constants.hpp"
#include "forces/interactions.hpp"
#include "forces/rolling_resistance.hpp"
#include "io/checkpoint.hpp"
#include "neighbours/pair_list.hpp"
#include "test_support.hpp"

using namespace rheodem;
using namespace rheodem::fixtures;

namespace {
constexpr std::size_t kRolling = std::size_t(state_index(PairStateSlot::rolling_spring));
constexpr double kA = 0.5;

ContactParams rolling_contact() {
  ContactParams c;
  c.k_n = 2000.0;
  c.k_t = 0.0;  // no sliding spring: the couples below are the rolling spring's alone
  c.mu = 1.0;
  c.k_r = 300.0;
  c.mu_r = 0.1;
  return c;
}
}  // namespace

TEST(RollingResistance, ClosedForm) {
  const ContactParams p = rolling_contact();
  const Vec3 n{1, 0, 0};
  const double R = rolling_radius(kA, 1.4 * kA);
  EXPECT_DOUBLE_EQ(R, kA * 1.4 * kA / (2.4 * kA));
  // Sphere 1 spinning about z on sphere 2 at rest: it rolls along +y (W x n = z x x = y).
  const Vec3 v = rolling_velocity({0, 0, 2.0}, {}, n, R);
  EXPECT_NEAR(norm(v - Vec3{0, 2.0 * R, 0}), 0.0, 1e-15);
  EXPECT_EQ(norm(rolling_velocity({0.3, -1, 2}, {0.3, -1, 2}, n, R)), 0.0);  // co-rotation: no rolling
  // Swapping the particles (n -> -n, W1 <-> W2) gives the same rolling velocity.
  EXPECT_NEAR(norm(rolling_velocity({}, {0, 0, 2.0}, -1.0 * n, R) - v), 0.0, 1e-15);
  // The spring grows by dt v_r (its normal part dropped) and its couple opposes the spin.
  const double delta = 0.01, dt = 1e-3;
  const Vec3 xi = rolling_spring({}, n, v + Vec3{5.0, 0, 0}, delta, dt, p);
  EXPECT_NEAR(norm(xi - dt * Vec3{0, 2.0 * R, 0}), 0.0, 1e-15);
  const PairForce c = rolling_couple(xi, n, R, p);
  EXPECT_NEAR(c.torque1.z, -p.k_r * R * norm(xi), 1e-15);  // R n x (-k_r xi) = -k_r R |xi| z
  EXPECT_EQ(norm(c.force1), 0.0);
  EXPECT_NEAR(norm(c.torque1 + c.torque2), 0.0, 1e-18);
  EXPECT_LT(dot(c.torque1, Vec3{0, 0, 2.0}), 0.0);  // it does negative work on the spin
  // Capped at k_r |xi| = mu_r k_n delta, along the grown direction.
  const Vec3 big = rolling_spring({0, 1.0, 0}, n, {}, delta, dt, p);
  EXPECT_NEAR(p.k_r * norm(big), p.mu_r * p.k_n * delta, 1e-12);
  EXPECT_GT(big.y, 0.0);
  EXPECT_TRUE(rolling_at_limit(big, delta, p));
  EXPECT_FALSE(rolling_at_limit(xi, delta, p));
  // The matrix's scalars: rotational only, h k_r R^2 (PSD: YC11 YC22 - YC12^2 = 0), none at the limit.
  const LubricationScalars s = rolling_resistance_scalars(kA, 1.4 * kA, delta, xi, dt, p);
  EXPECT_DOUBLE_EQ(s.yc11, dt * p.k_r * R * R);
  EXPECT_DOUBLE_EQ(s.yc12, -s.yc11);
  EXPECT_EQ(s.xa + s.ya + s.yb11 + s.yb21, 0.0);
  EXPECT_EQ(rolling_resistance_scalars(kA, 1.4 * kA, delta, big, dt, p).yc11, 0.0);
}

// A touching pair, sphere 1 spinning about z: over k steps of dt its rolling spring is
// k dt R W x n until the limit, its couple the law's, in both pair-loop stages; the spring
// survives a list rebuild and a checkpoint, and is forgotten when the pair opens.
TEST(RollingResistance, PairLoopHistoryAndCheckpoint) {
  for (const bool lanes : {false, true}) {
    SCOPED_TRACE(lanes ? "lanes" : "scalar");
    InteractionSettings s;
    s.lubrication = false;
    s.eta_f = 0.0;
    s.contact = rolling_contact();
    s.simd_lanes = lanes;
    Particles p;
    const double delta = 0.01;
    p.add({0.6 * kA, 0.1, 0.2}, kA, 0, 1.0);
    p.add({0.6 * kA - (2.4 * kA - delta), 0.1, 0.2}, 1.4 * kA, 1, 1.0);
    p.angular_velocity[0] = {0, 0, 2.0};
    const Box box = Box::triclinic(6, 6, 6);
    NeighbourList nl(0.0, 0.2);
    nl.build(box, p.position, p.radius);
    ASSERT_EQ(nl.pairs().size(), 1);
    ContactHistory h;
    PairBuffers b;
    const double dt = 1e-3, R = rolling_radius(kA, 1.4 * kA);
    for (int k = 1; k <= 3; ++k) {
      compute_forces(box, ImposedFlow::simple_shear(0.0), nl.pairs(), s, dt, p, h, b);
      ASSERT_EQ(h.of(PairStateSlot::rolling_spring).size(), 1u);
      EXPECT_NEAR(h.of(PairStateSlot::rolling_spring)[0].y, k * dt * 2.0 * R, 1e-15) << k;
      EXPECT_NEAR(p.torque[0].z, -s.contact.k_r * R * k * dt * 2.0 * R, 1e-12) << k;
      EXPECT_NEAR(p.torque[1].z, -p.torque[0].z, 1e-15) << k;  // a couple: no net torque, no force
      EXPECT_NEAR(norm(p.force[0] - s.contact.k_n * delta * Vec3{1, 0, 0}), 0.0, 1e-9);
    }
    // A checkpoint stores it (version 8) and a new run restores it; a rebuilt list carries it.
    SimulationSnapshot snap;
    snap.particles = p;
    snap.reference_positions = p.position;
    snap.lattice = snap.initial_lattice = snap.reference_lattice = box.lattice();
    snap.contacts = stored_contacts(nl.pairs(), h, p.id);
    const std::string path = (std::filesystem::temp_directory_path() / "rheodem_rolling.chk").string();
    write_checkpoint(path, snap, "sig", 0);
    const SimulationSnapshot back = read_checkpoint(path, "sig", nullptr);
    std::filesystem::remove(path);
    ASSERT_EQ(back.contacts.size(), 1u);
    EXPECT_EQ(back.contacts[0].state[kRolling], h.of(PairStateSlot::rolling_spring)[0]);
    ContactHistory restored;
    EXPECT_EQ(restore_contacts(nl.pairs(), back.contacts, p.index_of_id(), restored), 0);
    EXPECT_EQ(restored.of(PairStateSlot::rolling_spring)[0], h.of(PairStateSlot::rolling_spring)[0]);
    const ContactHistory carried = transfer_history(nl.pairs(), h, nl.pairs());
    EXPECT_EQ(carried.of(PairStateSlot::rolling_spring)[0], h.of(PairStateSlot::rolling_spring)[0]);
    // Held at the limit after many steps: |torque| = R mu_r k_n delta.
    for (int k = 0; k < 400; ++k) compute_forces(box, ImposedFlow::simple_shear(0.0), nl.pairs(), s, dt, p, h, b);
    EXPECT_NEAR(p.torque[0].z, -R * s.contact.mu_r * s.contact.k_n * delta, 1e-9);
    // Apart: forgotten.
    p.position[1].x -= 2 * delta;
    compute_forces(box, ImposedFlow::simple_shear(0.0), nl.pairs(), s, dt, p, h, b);
    EXPECT_EQ(h.of(PairStateSlot::rolling_spring)[0], Vec3{});
    EXPECT_EQ(norm(p.torque[0]), 0.0);
  }
}

namespace {
// Two equal spheres touching on the compression axis (x) of planar extension, held together
// by the flow, their rolling spring preloaded with xi0 along y. They roll back against their
// rotational drag zeta_r = 8 pi eta_f a^3, counter-rotating (W2 = -W1: no sliding), so
//   d xi / dt = -k_r R^2 (2 / zeta_r) xi,  xi(t) = xi0 exp(-lambda t).
// Returns |xi(t)| / |xi0| and exp(-lambda t).
std::pair<double, double> relaxation(Integrator integrator, double dt, double t) {
  SimulationSettings s = model_settings(FlowKind::planar, 0.001, dt);
  s.integrator = integrator;
  s.overdamped.exact_springs = true;
  s.overdamped.tolerance = 1e-10;
  s.interactions.lubrication = false;
  s.interactions.contact.k_r = 0.025;
  s.interactions.contact.mu_r = 100.0;  // the limit mu_r k_n delta = 0.047 (the load k_n delta ~ 4.7e-4)
  const double zeta = 6 * kPi * 0.1 * kA, k_n = s.interactions.contact.k_n;
  const double d = 1.0 - (zeta / 2) * 0.001 / k_n;  // the steady overlap under the flow's load
  Particles p;
  p.add({0.5 * d, 0, 0}, kA, 0, 1.0);
  p.add({-0.5 * d, 0, 0}, kA, 1, 1.0);
  const Box box = Box::triclinic(10, 10, 10);
  SimulationSnapshot snap = Simulation(s, p, box).snapshot();
  EXPECT_EQ(snap.contacts.size(), 1u);
  const double xi0 = 0.05;
  snap.contacts[0].state[kRolling] = {0, xi0, 0};
  // At rest: the drag of the flow pressing them together is then the contact's force (moving
  // with the flow, as a new run starts them, Verlet's spheres would bounce apart, lubrication
  // being off).
  for (Vec3& v : snap.particles.velocity) v = Vec3{};
  Simulation sim(s, snap);
  const long steps = std::lround(t / dt);
  for (long k = 0; k < steps; ++k) sim.step();
  const SimulationSnapshot end = sim.snapshot();
  EXPECT_EQ(end.contacts.size(), 1u);
  const double R = kA / 2, zeta_r = 8 * kPi * 0.1 * kA * kA * kA;
  const double lambda = s.interactions.contact.k_r * R * R * 2.0 / zeta_r;
  EXPECT_NEAR(end.contacts[0].state[kRolling].x, 0.0, 1e-12);
  return {norm(end.contacts[0].state[kRolling]) / xi0, std::exp(-lambda * double(steps) * dt)};
}
}  // namespace

TEST(RollingResistance, BothIntegratorsRelaxAPreloadedRollingSpringAsTheClosedFormDoes) {
  // lambda = 0.00995: over t = 100 the spring falls to 0.37. The inertialess step (backward
  // Euler on the spring) is first order in dt; velocity-Verlet lags by the rotational
  // inertia's time I / zeta_r = 0.17 (St -> 0 against 1 / lambda = 100).
  const auto [od, od_exact] = relaxation(Integrator::overdamped, 0.25, 100.0);
  EXPECT_NEAR(od / od_exact, 1.0, 4e-3) << od << " " << od_exact;
  const auto [od2, od2_exact] = relaxation(Integrator::overdamped, 0.5, 100.0);
  EXPECT_NEAR(std::log2(std::log(od2 / od2_exact) / std::log(od / od_exact)), 1.0, 0.2);  // first order
  const auto [vv, vv_exact] = relaxation(Integrator::verlet, 5e-4, 100.0);
  EXPECT_NEAR(vv / vv_exact, 1.0, 4e-3) << vv << " " << vv_exact;
  std::printf("xi(100)/xi0 / exp(-lambda t) - 1: inertialess dt 0.25 %.2e, dt 0.5 %.2e; Verlet %.2e\n",
              od / od_exact - 1, od2 / od2_exact - 1, vv / vv_exact - 1);
}

// A short dense frictional run with strong rolling resistance (not in the paper's model): it
// runs in both integrators, and resisting the particles' rolling raises the shear stress.
TEST(RollingResistance, DenseRunsInBothIntegratorsAndRaisesTheViscosity) {
  const PackingResult pk = packing(100, 0.55, 5);
  for (const Integrator integrator : {Integrator::verlet, Integrator::overdamped}) {
    const bool verlet = integrator == Integrator::verlet;
    SCOPED_TRACE(verlet ? "verlet" : "overdamped");
    auto viscosity = [&](double k_r) {
      SimulationSettings s = model_settings(FlowKind::shear, 0.05, verlet ? 5e-4 : 0.02);
      s.integrator = integrator;
      s.overdamped.exact_springs = false;  // the linearised implicit springs, rolling included
      s.interactions.contact.k_r = k_r;
      s.interactions.contact.mu_r = 0.5;
      Simulation sim(s, pk.particles, pk.box);
      const int steps = verlet ? 20000 : 500;  // strain 0.5
      double sum = 0.0;
      int samples = 0;
      for (int k = 0; k < steps; ++k) {
        sim.step();
        if (k >= steps / 2 && k % (steps / 50) == 0) {
          sum += sim.measure().stress.total()(0, 1);
          ++samples;
        }
      }
      return sum / samples;
    };
    const double without = viscosity(0.0), with = viscosity(2000.0 * 2 / 7.0);
    std::printf("%s: sigma_xy %.4g without rolling resistance, %.4g with\n", verlet ? "verlet" : "overdamped",
                without, with);
    EXPECT_GT(with, 1.5 * without) << with << " " << without;  // measured: 3.5x (Verlet), 2.8x
  }
}
