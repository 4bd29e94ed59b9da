// The pair loop and the stress built from it: Newton's third law over a dense
// random system, Stokes drag relative to the imposed flow, contact history reset on
// opening, the momentum budget of velocity-Verlet, and the signs of the stresslets.
#include <gtest/gtest.h>

#include "forces/pair_geometry.hpp"

#include <algorithm>
#include <limits>
#include <random>
#include <string>

#include <omp.h>

#include "state/wrap.hpp"
#include "core/constants.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/drag.hpp"
#include "forces/interactions.hpp"
#include "init/packing.hpp"
#include "integrate/velocity_verlet.hpp"
#include "observables/contact_statistics.hpp"
#include "observables/flow_observables.hpp"
#include "observables/stress.hpp"
#include "test_support.hpp"

using namespace rheodem;

namespace {
constexpr double kA = 0.5, kEta = 0.1;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

InteractionSettings settings(double mu = 1.0) {
  InteractionSettings s;
  s.eta_f = kEta;
  s.lub = {kEta, 0.05 * kA, 0.001 * kA};
  s.contact = {5000.0, 5000.0 * 2.0 / 7.0, mu};
  return s;
}

// A dense random packing with random velocities (many lubricated and touching pairs).
struct Dense {
  Particles p;
  Box box;
};
Dense dense(int n, double phi, std::uint64_t seed) {
  PackingSpec spec;
  spec.n = n;
  spec.phi = phi;
  spec.seed = seed;
  spec.overlap_tolerance = 0.02;  // keep some contacts
  spec.max_iterations = 30;
  PackingResult r = random_packing(spec);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 0.01);
  for (std::size_t i = 0; i < r.particles.size(); ++i) {
    r.particles.velocity[i] = {g(rng), g(rng), g(rng)};
    r.particles.angular_velocity[i] = {g(rng), g(rng), g(rng)};
  }
  return {r.particles, r.box};
}

Vec3 drag_sum(const Particles& p, const ImposedFlow& flow) {
  Vec3 s;
  for (std::size_t i = 0; i < p.size(); ++i)
    s += stokes_drag(p.radius[i], kEta, p.velocity[i], p.angular_velocity[i],
                     flow.velocity(p.position[i]), flow.angular_velocity)
             .force;
  return s;
}
}  // namespace

TEST(Interactions, PairForcesCancelSoTotalForceIsTheDrag) {
  Dense d = dense(400, 0.55, 5);
  const ImposedFlow flow = ImposedFlow::simple_shear(0.01);
  NeighbourList nl(0.05 * kA, 0.2 * kA);
  nl.build(d.box, d.p.position, d.p.radius);
  ContactHistory h;
  PairBuffers b;
  compute_forces(d.box, flow, nl.pairs(), settings(), 1e-4, d.p, h, b);
  Vec3 total;
  double scale = 0.0;
  for (std::size_t i = 0; i < d.p.size(); ++i) {
    total += d.p.force[i];
    scale = std::max(scale, norm(d.p.force[i]));
  }
  int touching = 0;
  for (auto t : h.touching) touching += t;
  ASSERT_GT(touching, 10) << "the test needs contacts";
  EXPECT_LT(norm(total - drag_sum(d.p, flow)), 1e-11 * scale * double(d.p.size()));
}

namespace {
// Each particle's force and torque summed pair by pair from the pair laws' own geometry
// (lubrication_force and contact_force from the kinematics alone), with each pair's
// spring advanced as the pair loop must: the reference for the batched pair loop.
struct Reference {
  std::vector<Vec3> force, torque, spring;
  std::vector<std::uint8_t> touching;
};
Reference pair_by_pair(const Box& box, const ImposedFlow& flow, const PairList& list, const InteractionSettings& s,
                       double dt, const Particles& p, const ContactHistory& before) {
  const int n = int(p.size());
  Reference ref;
  ref.force.resize(n);
  ref.torque.resize(n);
  ref.spring.assign(list.size(), Vec3{});
  ref.touching.assign(list.size(), 0);
  for (int i = 0; i < n; ++i) {
    const DragResult d = stokes_drag(p.radius[i], s.eta_f, p.velocity[i], p.angular_velocity[i],
                                     flow.velocity(p.position[i]), flow.angular_velocity);
    ref.force[i] += d.force;
    ref.torque[i] += d.torque;
  }
  for (int i = 0; i < n; ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const int j = list.partner[q];
      PairKinematics k;
      k.r = listed_pair_geometry(box, p, list, i, q).r;
      k.a1 = p.radius[i];
      k.a2 = p.radius[j];
      k.U1 = p.velocity[i];
      k.U2 = p.velocity[j] + flow.gradient * box.shift(list.image[q]);
      k.W1 = p.angular_velocity[i];
      k.W2 = p.angular_velocity[j];
      PairForce f;
      const double gap = norm(k.r) - (k.a1 + k.a2);
      if (gap <= s.lub.h_cut) f = lubrication_force(k, s.lub);
      if (gap < 0.0) {
        const ContactResult c = contact_force(k, before.spring.empty() ? Vec3{} : before.spring[q], dt, s.contact);
        f.force1 += c.force.force1;
        f.torque1 += c.force.torque1;
        f.torque2 += c.force.torque2;
        ref.spring[q] = c.spring;
        ref.touching[q] = 1;
      }
      ref.force[i] += f.force1;
      ref.force[j] -= f.force1;
      ref.torque[i] += f.torque1;
      ref.torque[j] += f.torque2;
    }
  return ref;
}

void expect_matches_pair_by_pair(const Box& box, const ImposedFlow& flow, const InteractionSettings& s, Particles& p,
                                 int steps) {
  NeighbourList nl(0.05 * kA, 0.2 * kA);
  nl.build(box, p.position, p.radius);
  ContactHistory h;
  PairBuffers b;
  const double dt = 1e-3;
  for (int step = 0; step < steps; ++step) {
    const ContactHistory before = h;
    compute_forces(box, flow, nl.pairs(), s, dt, p, h, b);
    const Reference ref = pair_by_pair(box, flow, nl.pairs(), s, dt, p, before);
    double scale = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) scale = std::max({scale, norm(ref.force[i]), norm(ref.torque[i])});
    int touching = 0;
    for (int q = 0; q < nl.pairs().size(); ++q) {
      ASSERT_EQ(h.touching[q], ref.touching[q]) << "pair " << q;
      EXPECT_LE(norm(h.spring[q] - ref.spring[q]), 1e-13 * kA) << "pair " << q;
      touching += ref.touching[q];
    }
    ASSERT_GT(touching, 10) << "the test needs contacts";
    for (std::size_t i = 0; i < p.size(); ++i) {
      EXPECT_LE(norm(p.force[i] - ref.force[i]), 1e-12 * scale) << "particle " << i << " step " << step;
      EXPECT_LE(norm(p.torque[i] - ref.torque[i]), 1e-12 * scale) << "particle " << i << " step " << step;
    }
    for (std::size_t i = 0; i < p.size(); ++i) p.position[i] += 1e-3 * p.velocity[i];  // springs grow, contacts change
  }
}
}  // namespace

// The pair loop works in batches of pairs and in stages (interactions.cpp): each particle's
// force and torque must still be its drag plus every pair law it takes part in.
TEST(Interactions, BatchedPairLoopEqualsThePairLawsSummedPairByPair) {
  Dense d = dense(400, 0.55, 7);  // two radii: tabulated coefficients
  expect_matches_pair_by_pair(d.box, ImposedFlow::simple_shear(0.01), settings(), d.p, 3);
}

// Threads get contiguous shares of the particles with equal pair-loop work (not equal
// numbers of particles); every particle must be evaluated exactly as on one thread.
TEST(Interactions, ForcesAreBitIdenticalForAnyThreadCount) {
  Dense d = dense(400, 0.55, 11);
  NeighbourList nl(0.05 * kA, 0.2 * kA);
  nl.build(d.box, d.p.position, d.p.radius);
  const ImposedFlow flow = ImposedFlow::simple_shear(0.01);
  const int saved = omp_get_max_threads();
  std::vector<Vec3> force1, torque1;
  for (int threads : {1, 2, 3, 5}) {
    omp_set_num_threads(threads);
    Particles p = d.p;
    std::fill(p.force.begin(), p.force.end(), Vec3{kNaN, kNaN, kNaN});  // a particle left out stays NaN
    std::fill(p.torque.begin(), p.torque.end(), Vec3{kNaN, kNaN, kNaN});
    // Also with the threads' shares far from equal (the split adapts to measured times).
    for (const bool skewed : {false, true}) {
      if (skewed && threads == 1) continue;
      Particles q = p;
      ContactHistory h;
      PairBuffers b;
      if (skewed) {
        b.thread_weight.assign(threads, 1.0);
        b.thread_seconds.assign(threads, 0.0);
        b.thread_weight[0] = 0.15;
        b.thread_weight[threads - 1] = 2.5;
      }
      const ForceReport r = compute_forces(d.box, flow, nl.pairs(), settings(), 1e-3, q, h, b);
      ASSERT_TRUE(r.finite) << threads << " threads: particle " << r.first_bad;
      if (threads == 1) {
        force1 = q.force;
        torque1 = q.torque;
        continue;
      }
      for (std::size_t i = 0; i < q.size(); ++i) {
        ASSERT_EQ(q.force[i], force1[i]) << threads << " threads, skewed " << skewed << ", particle " << i;
        ASSERT_EQ(q.torque[i], torque1[i]) << threads << " threads, skewed " << skewed << ", particle " << i;
      }
      // The shares then move (towards equal times, which a test cannot time reliably), by at
      // most a factor 1.2 each and still summing to the number of threads.
      if (skewed) {
        double sum = 0.0;
        for (double w : b.thread_weight) sum += w;
        EXPECT_NEAR(sum, threads, 1e-12);
        const double total_before = 0.15 + 2.5 + (threads - 2);
        const double w0 = b.thread_weight[0] * total_before / threads;  // in the old units
        EXPECT_GE(w0, 0.15 / 1.2 / 1.2 - 1e-12);
        EXPECT_LE(w0, 0.15 * 1.2 * 1.2 + 1e-12);
      }
    }
  }
  omp_set_num_threads(saved);
}

// Four pairs at a time in AVX lanes (InteractionSettings::simd_lanes) must give the scalar
// laws' results: the same operations in the same order on each lane, the lanes fusing
// multiply-adds (the pair loop's stages are compiled for AVX2 and FMA) where the scalar
// code does not (the generic build; a native build contracts both, differently). So the
// results must agree to rounding, and a sliding flag may differ for a contact at the
// Coulomb limit to rounding. (Without the fused multiply-adds they agreed to the last bit.)
constexpr bool kBitForBit = false;

void expect_same(const Vec3& lanes, const Vec3& scalar, double scale) {
  if (kBitForBit) {
    EXPECT_EQ(lanes, scalar);
  } else {
    EXPECT_LE(norm(lanes - scalar), 1e-10 * scale);
  }
}

void expect_lanes_equal_scalar(const Box& box, const ImposedFlow& flow, InteractionSettings s, const Particles& start,
                               int steps) {
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma"))
    GTEST_SKIP() << "this CPU has no AVX2 and FMA: the pair loop never uses lanes here";
  NeighbourList nl(0.05 * kA, 0.2 * kA);
  nl.build(box, start.position, start.radius);
  Particles p[2] = {start, start};
  ContactHistory h[2];
  PairBuffers b[2];
  for (int step = 0; step < steps; ++step) {
    ForceReport r[2];
    for (int k = 0; k < 2; ++k) {
      s.simd_lanes = k == 0;
      r[k] = compute_forces(box, flow, nl.pairs(), s, 1e-3, p[k], h[k], b[k]);
    }
    if (kBitForBit) {
      ASSERT_EQ(r[0].max_overlap, r[1].max_overlap);
    } else {
      ASSERT_NEAR(r[0].max_overlap, r[1].max_overlap, 1e-12);
    }
    double scale = 0.0;  // the largest force or torque of the pairs or particles
    for (int q = 0; q < nl.pairs().size(); ++q)
      scale = std::max({scale, norm(b[1].pair[q].force), norm(b[1].pair[q].torque2)});
    for (std::size_t i = 0; i < start.size(); ++i) scale = std::max({scale, norm(p[1].force[i]), norm(p[1].torque[i])});
    int lubricated = 0, touching = 0, sliding = 0;
    for (int q = 0; q < nl.pairs().size(); ++q) {
      SCOPED_TRACE("pair " + std::to_string(q) + " step " + std::to_string(step));
      lubricated += b[1].pair[q].force == Vec3{} ? 0 : 1;
      touching += h[1].touching[q];
      sliding += h[1].sliding[q];
      expect_same(b[0].pair[q].force, b[1].pair[q].force, scale);
      ASSERT_EQ(h[0].force.size(), h[1].force.size());
      if (!h[1].force.empty()) expect_same(h[0].force[q], h[1].force[q], scale);
      expect_same(b[0].pair[q].torque2, b[1].pair[q].torque2, scale);
      expect_same(h[0].spring[q], h[1].spring[q], 0.01 * kA);
      ASSERT_EQ(h[0].touching[q], h[1].touching[q]);
      if (kBitForBit) {
        ASSERT_EQ(h[0].sliding[q], h[1].sliding[q]);
      }
    }
    ASSERT_GT(lubricated, 40) << "the test needs many lubricated pairs";
    ASSERT_GT(touching, 20) << "the test needs contacts";
    if (step > 0) {
      ASSERT_GT(sliding, 0) << "the test needs sliding contacts";
    }
    for (std::size_t i = 0; i < start.size(); ++i) {
      SCOPED_TRACE("particle " + std::to_string(i) + " step " + std::to_string(step));
      expect_same(p[0].force[i], p[1].force[i], scale);
      expect_same(p[0].torque[i], p[1].torque[i], scale);
    }
    for (Particles& pk : p)
      for (std::size_t i = 0; i < pk.size(); ++i) pk.position[i] += 1e-3 * pk.velocity[i];
  }
}

TEST(Interactions, PairLawsInSimdLanesEqualTheScalarLawsToRounding) {
  Dense d = dense(400, 0.55, 13);  // two radii (tabulated), pairs across the periodic cell
  const Mat3 gradient{{{{0.01, 0.003, 0.0}, {0.0, -0.005, 0.0}, {0.0, 0.002, -0.005}}}};
  for (auto& w : d.p.angular_velocity) w *= 100.0;  // slip enough for some contacts to slide
  expect_lanes_equal_scalar(d.box, ImposedFlow::from_gradient(gradient, 0.01), settings(0.05), d.p, 3);
  // With both dashpots.
  InteractionSettings damped = settings(0.05);
  damped.contact.gamma_n = 30.0;
  damped.contact.gamma_t = 10.0;
  expect_lanes_equal_scalar(d.box, ImposedFlow::simple_shear(0.01), damped, d.p, 3);
  // Radii all different: the coefficients computed per pair, not tabulated.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.97, 1.03);
  for (double& a : d.p.radius) a *= u(rng);
  expect_lanes_equal_scalar(d.box, ImposedFlow::simple_shear(0.01), settings(0.05), d.p, 3);
}

TEST(Interactions, BatchedPairLoopWithManyRadiiAndAParticleOfManyPairs) {
  // A large sphere listed first with 100 spheres of all different radii around it, at gaps
  // from -0.01 to 0.04: more own pairs than a batch holds (kBatchPairs = 64), so it gets a
  // batch of its own, and no coefficient table (more than kMaxRadiusClasses radii).
  const double big = 2.5, L = 16.0;
  const Box box = Box::triclinic(L, L, L);
  const Vec3 centre{0.5 * L, 0.5 * L, 0.5 * L};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 0.01);
  Particles p;
  p.add(centre, big, 2, 1.0);
  const int around = 100;
  for (int k = 0; k < around; ++k) {  // Fibonacci directions: neighbours 1.06 apart
    const double z = 1.0 - (2.0 * k + 1.0) / around, rho = std::sqrt(1.0 - z * z);
    const double phi = k * kPi * (3.0 - std::sqrt(5.0));
    const double radius = kA * (0.97 + 0.06 * u(rng));
    const double dist = big + radius - 0.01 + 0.05 * u(rng);
    p.add(centre + dist * Vec3{rho * std::cos(phi), rho * std::sin(phi), z}, radius, 1, 1.0);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] = {g(rng), g(rng), g(rng)};
    p.angular_velocity[i] = {g(rng), g(rng), g(rng)};
  }
  NeighbourList nl(0.05 * kA, 0.2 * kA);
  nl.build(box, p.position, p.radius);
  ASSERT_GT(nl.pairs().first[1] - nl.pairs().first[0], 64) << "the large sphere needs more pairs than a batch";
  const Mat3 gradient{{{{0.01, 0.003, 0.0}, {0.0, -0.005, 0.0}, {0.0, 0.002, -0.005}}}};
  expect_matches_pair_by_pair(box, ImposedFlow::from_gradient(gradient, 0.01), settings(0.3), p, 3);
}

TEST(Interactions, MomentumChangeEqualsTheDragImpulse) {
  Dense d = dense(300, 0.5, 9);
  const ImposedFlow flow = ImposedFlow::simple_shear(0.05);
  NeighbourList nl(0.05 * kA, 0.2 * kA);
  nl.build(d.box, d.p.position, d.p.radius);
  ContactHistory h;
  PairBuffers b;
  const InteractionSettings s = settings();
  const double dt = 2e-4;
  auto momentum = [&] {
    Vec3 m;
    for (std::size_t i = 0; i < d.p.size(); ++i) m += d.p.mass[i] * d.p.velocity[i];
    return m;
  };
  compute_forces(d.box, flow, nl.pairs(), s, dt, d.p, h, b);
  // The drag on the state each force evaluation saw (half-step velocities).
  Vec3 drag = drag_sum(d.p, flow);
  const Vec3 m0 = momentum();
  Vec3 impulse;
  for (int step = 0; step < 50; ++step) {
    impulse += (0.5 * dt) * drag;
    kick(d.p, 0.5 * dt);
    drift(d.p, dt);
    ASSERT_FALSE(nl.needs_rebuild(d.box, d.p.position));
    compute_forces(d.box, flow, nl.pairs(), s, dt, d.p, h, b);
    drag = drag_sum(d.p, flow);
    impulse += (0.5 * dt) * drag;
    kick(d.p, 0.5 * dt);
  }
  const Vec3 dm = momentum() - m0;
  EXPECT_GT(norm(impulse), 0.0);
  EXPECT_LT(norm(dm - impulse), 1e-9 * norm(impulse) + 1e-15);
}

TEST(Interactions, DragIsRelativeToTheImposedFlow) {
  const ImposedFlow flow = ImposedFlow::simple_shear(0.2);
  const Vec3 x{0.3, 1.5, -0.2};
  // A sphere moving and spinning with the fluid feels nothing.
  DragResult d = stokes_drag(kA, kEta, flow.velocity(x), flow.angular_velocity, flow.velocity(x),
                             flow.angular_velocity);
  EXPECT_EQ(norm(d.force), 0.0);
  EXPECT_EQ(norm(d.torque), 0.0);
  // At rest it is pulled along U_x = g y with 6 pi eta a g y, and turned with Omega_z = -g/2.
  d = stokes_drag(kA, kEta, {}, {}, flow.velocity(x), flow.angular_velocity);
  EXPECT_NEAR(d.force.x, 6 * kPi * kEta * kA * 0.2 * 1.5, 1e-15);
  EXPECT_NEAR(d.torque.z, 8 * kPi * kEta * kA * kA * kA * (-0.1), 1e-15);
}

TEST(Interactions, ContactHistoryIsForgottenWhenTheContactOpens) {
  Particles p;
  p.add({-0.49, 0, 0}, kA, 1, 1.0);
  p.add({0.49, 0, 0}, kA, 1, 1.0);
  p.velocity[0] = {0, 0.1, 0};
  const Box box = Box::triclinic(8, 8, 8);
  const ImposedFlow still = ImposedFlow::from_gradient(Mat3::zero(), 0.0);
  NeighbourList nl(0.05 * kA, 0.2 * kA);
  nl.build(box, p.position, p.radius);
  ContactHistory h;
  PairBuffers b;
  compute_forces(box, still, nl.pairs(), settings(), 1e-3, p, h, b);
  ASSERT_EQ(h.touching[0], 1);
  ASSERT_GT(norm(h.spring[0]), 0.0);
  p.position[1].x = 0.51;  // open the contact
  compute_forces(box, still, nl.pairs(), settings(), 1e-3, p, h, b);
  EXPECT_EQ(h.touching[0], 0);
  EXPECT_EQ(norm(h.spring[0]), 0.0);
  p.position[1].x = 0.49;  // touch again: the spring starts from zero
  compute_forces(box, still, nl.pairs(), settings(), 1e-3, p, h, b);
  EXPECT_NEAR(h.spring[0].y, 0.1 * 1e-3, 1e-15);
}

TEST(Stress, PairsApproachingAlongTheCompressionalAxisGivePositiveShearStressAndPressure) {
  // Shear U_x = g y compresses along (1,-1)/sqrt2. Two spheres on that axis, moving
  // affinely, close their gap: lubrication pushes them apart, the stresslet is
  // compressive (P > 0) and adds to sigma_xy > 0.
  const double g = 0.1;
  const ImposedFlow flow = ImposedFlow::simple_shear(g);
  Particles p;
  const Vec3 n = Vec3{1, -1, 0} / std::sqrt(2.0);
  const double sep = 2 * kA + 0.01 * kA;
  p.add(0.5 * sep * n, kA, 1, 1.0);
  p.add(-0.5 * sep * n, kA, 1, 1.0);
  for (int i = 0; i < 2; ++i) p.velocity[i] = flow.velocity(p.position[i]);
  const Box box = Box::triclinic(8, 8, 8);
  NeighbourList nl(0.05 * kA, 0.2 * kA);
  nl.build(box, p.position, p.radius);
  ContactHistory h;
  PairBuffers b;
  compute_forces(box, flow, nl.pairs(), settings(), 1e-4, p, h, b);
  const StressParts s = measure_stress(box, flow, p, nl.pairs(), b, h, settings());
  EXPECT_GT(s.of(PairLaw::lubrication)(0, 1), 0.0);
  EXPECT_GT(-trace(s.of(PairLaw::lubrication)) / 3.0, 0.0);
  // Overlapping pair: contact stress is compressive.
  p.position[0] = {0.45, 0, 0};
  p.position[1] = {-0.45, 0, 0};
  for (int i = 0; i < 2; ++i) p.velocity[i] = flow.velocity(p.position[i]);
  p.velocity[0] += Vec3{-0.01, 0.002, 0.0};  // approaching, and sliding (in y: no trace)
  compute_forces(box, flow, nl.pairs(), settings(), 1e-4, p, h, b);
  const StressParts c = measure_stress(box, flow, p, nl.pairs(), b, h, settings());
  EXPECT_NEAR(-trace(c.of(PairLaw::contact)) / 3.0, 5000.0 * 0.1 * 0.9 / 3.0 / box.volume(), 1e-12);
  // The pair loop keeps a pair's force (lubrication + contact) and its contact part: the
  // lubrication stress of a touching pair is what the lubrication law alone gives.
  ASSERT_EQ(nl.pairs().size(), 1);
  PairKinematics k;
  k.r = listed_pair_geometry(box, p, nl.pairs(), 0, 0).r;
  k.a1 = k.a2 = kA;
  k.U1 = p.velocity[0];
  k.U2 = p.velocity[1] + flow.gradient * box.shift(nl.pairs().image[0]);
  k.W1 = p.angular_velocity[0];
  k.W2 = p.angular_velocity[1];
  LubricationParams lub = settings().lub;
  const Vec3 fh = lubrication_force(k, lub).force1;
  const Mat3 expected = (-0.5 / box.volume()) * (outer(fh, k.r) + outer(k.r, fh));
  ASSERT_GT(norm(fh), 0.0);
  for (int a = 0; a < 3; ++a)
    for (int b2 = 0; b2 < 3; ++b2)
      EXPECT_NEAR(c.of(PairLaw::lubrication)(a, b2), expected(a, b2), 1e-12 * norm(fh) / box.volume()) << a << b2;
}

// The stress by origin of one touching, sliding, approaching pair: its contact part is
// -F_c r / V with the contact law's force (recomputed from the spring without dashpots,
// kept by the pair loop with them), and its lubrication part the lubrication law's.
TEST(Stress, ContactAndLubricationPartsOfATouchingPairWithAndWithoutDashpots) {
  for (const bool dashpots : {false, true}) {
    SCOPED_TRACE(dashpots ? "dashpots" : "springs only");
    const ImposedFlow flow = ImposedFlow::simple_shear(0.1);
    Particles p = fixtures::touching_sliding_pair(flow);
    p.angular_velocity[1] = {0.0, 0.0, 0.3};
    const Box box = Box::triclinic(8, 8, 8);
    NeighbourList nl(0.05 * kA, 0.2 * kA);
    nl.build(box, p.position, p.radius);
    ASSERT_EQ(nl.pairs().size(), 1);
    InteractionSettings s = settings();
    if (dashpots) s.contact.gamma_n = 30.0, s.contact.gamma_t = 10.0;
    ContactHistory h;
    PairBuffers b;
    const double dt = 1e-3;
    for (int step = 0; step < 3; ++step) compute_forces(box, flow, nl.pairs(), s, dt, p, h, b);
    const StressParts st = measure_stress(box, flow, p, nl.pairs(), b, h, s);
    // The laws applied directly to the pair, its spring grown over the same three steps.
    PairKinematics k;
    k.r = listed_pair_geometry(box, p, nl.pairs(), 0, 0).r;
    k.a1 = kA;
    k.a2 = 1.4 * kA;
    k.U1 = p.velocity[0];
    k.U2 = p.velocity[1];
    k.W1 = p.angular_velocity[0];
    k.W2 = p.angular_velocity[1];
    ContactResult c;
    for (int step = 0; step < 3; ++step) c = contact_force(k, c.spring, dt, s.contact);
    ASSERT_GT(norm(c.spring), 0.0);
    const Vec3 fc = c.force.force1, fh = lubrication_force(k, s.lub).force1;
    const Mat3 contact = (-1.0 / box.volume()) * outer(fc, k.r);
    const Mat3 lubrication = (-0.5 / box.volume()) * (outer(fh, k.r) + outer(k.r, fh));
    for (int a = 0; a < 3; ++a)
      for (int e = 0; e < 3; ++e) {
        EXPECT_NEAR(st.of(PairLaw::contact)(a, e), contact(a, e), 1e-12 * norm(fc) / box.volume()) << a << e;
        EXPECT_NEAR(st.of(PairLaw::lubrication)(a, e), lubrication(a, e), 1e-12 * norm(fc) / box.volume()) << a << e;
      }
    // Parameters that are not the evaluation's (dashpots without their kept forces) are refused.
    if (!dashpots) {
      InteractionSettings with = s;
      with.contact.gamma_n = 1.0;
      EXPECT_THROW(measure_stress(box, flow, p, nl.pairs(), b, h, with), std::logic_error);
    }
  }
}

TEST(Stress, EinsteinStressGivesNewtonianTroutonRatios) {
  // No pairs: sigma = 2 eta_f E (1 + 5/2 phi); Trouton's ratio is 4, 3, 6.
  Particles p;
  p.add({0, 0, 0}, kA, 1, 1.0);
  p.add({2, 2, 2}, 1.4 * kA, 2, 1.0);
  const Box box = Box::triclinic(6, 6, 6);
  const double phi = solid_volume(p) / box.volume();
  const double g = 0.01;
  NeighbourList nl(0.0, 0.1);
  nl.build(box, p.position, p.radius);
  PairBuffers b;
  b.resize(nl.pairs().size());
  ContactHistory h;
  h.resize(nl.pairs().size());
  auto viscosity = [&](FlowKind kind, const Mat3& grad) {
    const ImposedFlow f = ImposedFlow::from_gradient(grad, g);
    const StressParts s = measure_stress(box, f, p, nl.pairs(), b, h, settings());
    return flow_observables(kind, s.total(), f.strain_rate, g, kEta).viscosity;
  };
  Mat3 shear, planar, uni, bi;
  shear(0, 1) = g;
  planar(0, 0) = -g, planar(1, 1) = g;
  uni(0, 0) = uni(1, 1) = -g / 2, uni(2, 2) = g;
  bi(0, 0) = bi(1, 1) = g, bi(2, 2) = -2 * g;
  const double eta_s = viscosity(FlowKind::shear, shear);
  EXPECT_NEAR(eta_s, 1.0 + 2.5 * phi, 1e-12);
  EXPECT_NEAR(viscosity(FlowKind::planar, planar) / eta_s, 4.0, 1e-12);
  EXPECT_NEAR(viscosity(FlowKind::uniaxial, uni) / eta_s, 3.0, 1e-12);
  EXPECT_NEAR(viscosity(FlowKind::biaxial, bi) / eta_s, 6.0, 1e-12);
}

TEST(ContactStatistics, FabricOfAPairAlongXAndItsScalarPerFlow) {
  Particles p;
  p.add({-0.49, 0, 0}, kA, 1, 1.0);
  p.add({0.49, 0, 0}, kA, 1, 1.0);
  p.add({0, 2.5, 0}, kA, 1, 1.0);  // a third, untouched sphere
  const Box box = Box::triclinic(8, 8, 8);
  NeighbourList nl(0.05 * kA, 0.2 * kA);
  nl.build(box, p.position, p.radius);
  ContactHistory h;
  h.resize(nl.pairs().size());
  const ContactStatistics s = measure_contacts(box, p, nl.pairs(), h);
  EXPECT_EQ(s.contacts, 1);
  EXPECT_NEAR(s.mean_contacts, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(s.max_overlap, 0.02 / kA, 1e-12);
  EXPECT_NEAR(s.fabric(0, 0), 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(s.fabric(1, 1), -1.0 / 3.0, 1e-15);
  const Mat3 e = ImposedFlow::uniaxial(1.0).strain_rate;
  EXPECT_NEAR(scalar_component(FlowKind::uniaxial, s.fabric, e), -1.0, 1e-15);  // A_zz - A_xx
  EXPECT_NEAR(scalar_component(FlowKind::planar, s.fabric, e), -1.0, 1e-15);    // A_yy - A_xx
  EXPECT_NEAR(scalar_component(FlowKind::biaxial, s.fabric, e), 1.0, 1e-15);    // A_xx - A_zz
  EXPECT_NEAR(scalar_component(FlowKind::shear, s.fabric, e), 0.0, 1e-15);      // A_xy
}
