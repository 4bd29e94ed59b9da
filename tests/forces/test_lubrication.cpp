// The pair lubrication law: dissipative (symmetric positive semi-definite 12x12
// resistance), frame invariant, consistent under exchange of the two spheres, and
// with the physical signs of its Y^B and Y^C couplings (MODEL.md, "Checks that fix
// the signs").
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "forces/lubrication.hpp"

using namespace rheodem;

namespace {
constexpr double kA = 0.5, kEta = 0.1;
const LubricationParams kParams{kEta, 0.05 * kA, 0.001 * kA};

// Generalised force (F1, G1, F2, G2) for generalised velocity (U1, W1, U2, W2).
Eigen::Matrix<double, 12, 1> generalised_force(const Vec3& r, double a1, double a2,
                                               const Eigen::Matrix<double, 12, 1>& v) {
  PairKinematics k;
  k.r = r;
  k.a1 = a1;
  k.a2 = a2;
  k.U1 = {v[0], v[1], v[2]};
  k.W1 = {v[3], v[4], v[5]};
  k.U2 = {v[6], v[7], v[8]};
  k.W2 = {v[9], v[10], v[11]};
  const PairForce f = lubrication_force(k, kParams);
  Eigen::Matrix<double, 12, 1> g;
  g << f.force1.x, f.force1.y, f.force1.z, f.torque1.x, f.torque1.y, f.torque1.z, -f.force1.x,
      -f.force1.y, -f.force1.z, f.torque2.x, f.torque2.y, f.torque2.z;
  return g;
}

// The resistance matrix R with (F, G) = -R (U, W); the law is linear in velocities.
Eigen::Matrix<double, 12, 12> resistance_matrix(const Vec3& r, double a1, double a2) {
  Eigen::Matrix<double, 12, 12> R;
  for (int c = 0; c < 12; ++c) {
    Eigen::Matrix<double, 12, 1> e = Eigen::Matrix<double, 12, 1>::Zero();
    e[c] = 1.0;
    R.col(c) = -generalised_force(r, a1, a2, e);
  }
  return R;
}

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Vec3 v{g(rng), g(rng), g(rng)};
  return v / norm(v);
}

PairKinematics pair_along(const Vec3& n, double a1, double a2, double h) {
  PairKinematics k;
  k.a1 = a1;
  k.a2 = a2;
  k.r = (a1 + a2 + h) * n;
  return k;
}
}  // namespace

TEST(Lubrication, ResistanceMatrixIsSymmetricPositiveSemiDefinite) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> gap(0.0, 0.05 * kA);
  for (double beta : {1.0, 1.4, 1.0 / 1.4, 2.0}) {
    for (int trial = 0; trial < 25; ++trial) {
      const double a1 = kA, a2 = kA * beta;
      const Vec3 r = (a1 + a2 + gap(rng)) * random_unit(rng);
      const Eigen::Matrix<double, 12, 12> R = resistance_matrix(r, a1, a2);
      const double scale = R.cwiseAbs().maxCoeff();
      EXPECT_LT((R - R.transpose()).cwiseAbs().maxCoeff(), 1e-12 * scale) << "beta " << beta;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> es(0.5 * (R + R.transpose()));
      EXPECT_GT(es.eigenvalues().minCoeff(), -1e-12 * scale) << "beta " << beta;
    }
  }
}

TEST(Lubrication, RigidTranslationGivesNothing) {
  const Vec3 dir{0.3, -0.4, 0.866};
  PairKinematics k = pair_along(dir / norm(dir), kA, 1.4 * kA, 0.01 * kA);
  k.U1 = k.U2 = {0.3, -1.2, 0.7};
  const PairForce f = lubrication_force(k, kParams);
  EXPECT_EQ(norm(f.force1), 0.0);
  EXPECT_EQ(norm(f.torque1), 0.0);
  EXPECT_EQ(norm(f.torque2), 0.0);
}

TEST(Lubrication, RigidRotationResidualIsLinearInTheGap) {
  // In rigid rotation at gap h the lever arm is a1 + a2 + h, so the force is exactly
  // -YA11 h (Omega x n) eta and the torque on 1 is |YB11| h Omega_perp eta: both vanish
  // at contact for every beta only with +|YB| and the beta^2 form of YC12.
  std::mt19937_64 rng(7);
  for (double beta : {1.0, 1.4, 1.0 / 1.4}) {
    for (double h : {1e-3 * kA, 1e-2 * kA}) {
      const double a1 = kA, a2 = kA * beta;
      const Vec3 n = random_unit(rng);
      const Vec3 omega = 0.37 * random_unit(rng);
      PairKinematics k = pair_along(n, a1, a2, h);
      k.W1 = k.W2 = omega;
      k.U1 = cross(omega, k.r);  // x2 at the origin, x1 = r
      k.U2 = {};
      const PairForce f = lubrication_force(k, kParams);
      const Resistances res = lubrication_resistances(a1, a2, 2 * h / (a1 + a2));
      const Vec3 omega_perp = omega - dot(omega, n) * n;
      const Vec3 want_f = -kEta * res.YA11 * h * cross(omega, n);
      const Vec3 want_g = -kEta * res.YB11 * h * omega_perp;
      const double scale = kEta * res.YA11 * (a1 + a2) * norm(omega);
      EXPECT_LT(norm(f.force1 - want_f), 1e-12 * scale) << "beta " << beta << " h " << h;
      EXPECT_LT(norm(f.torque1 - want_g), 1e-12 * scale * a1) << "beta " << beta << " h " << h;
      EXPECT_LT(norm(f.force1), 1.01 * kEta * res.YA11 * h * norm(omega));
    }
  }
}

TEST(Lubrication, ExchangingTheSpheresGivesNewtonsThirdLaw) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  auto rv = [&] { return Vec3{g(rng), g(rng), g(rng)}; };
  for (double beta : {1.4, 1.0 / 1.4}) {
    PairKinematics k = pair_along(random_unit(rng), kA, kA * beta, 0.003 * kA);
    k.U1 = rv();
    k.U2 = rv();
    k.W1 = rv();
    k.W2 = rv();
    PairKinematics swapped = k;
    swapped.r = -k.r;
    std::swap(swapped.a1, swapped.a2);
    std::swap(swapped.U1, swapped.U2);
    std::swap(swapped.W1, swapped.W2);
    const PairForce f = lubrication_force(k, kParams);
    const PairForce s = lubrication_force(swapped, kParams);
    const double scale = norm(f.force1);
    EXPECT_LT(norm(f.force1 + s.force1), 1e-12 * scale);
    EXPECT_LT(norm(f.torque1 - s.torque2), 1e-12 * scale);
    EXPECT_LT(norm(f.torque2 - s.torque1), 1e-12 * scale);
  }
}

// Sphere 1 sits at +x of sphere 2 (n = x), gap 0.01 a.
TEST(LubricationSigns, RotatingSphereIsPushedAgainstItsSurfaceVelocityAndSlowed) {
  for (double beta : {1.0, 1.4, 1.0 / 1.4}) {
    PairKinematics k = pair_along({1, 0, 0}, kA, kA * beta, 0.01 * kA);
    k.W1 = {0, 0, 1.0};
    const Vec3 surface = cross(k.W1, -k.a1 * Vec3{1, 0, 0});  // velocity of 1's surface at the gap
    const PairForce f = lubrication_force(k, kParams);
    EXPECT_LT(dot(f.force1, surface), 0.0);
    EXPECT_LT(dot(f.torque1, k.W1), 0.0);
    // ... and drags the fixed sphere 2 along that surface velocity.
    EXPECT_GT(dot(-f.force1, surface), 0.0);
  }
}

TEST(LubricationSigns, SlidingSphereIsResistedAndTurnedToRoll) {
  for (double beta : {1.0, 1.4, 1.0 / 1.4}) {
    PairKinematics k = pair_along({1, 0, 0}, kA, kA * beta, 0.01 * kA);
    k.U1 = {0, 0.2, 0};
    // Rolling on sphere 2: the contact point x1 - a1 n is at rest.
    const Vec3 rolling{0, 0, 0.2 / k.a1};
    ASSERT_LT(norm(k.U1 + cross(rolling, -k.a1 * Vec3{1, 0, 0})), 1e-15);
    const PairForce f = lubrication_force(k, kParams);
    EXPECT_LT(dot(f.force1, k.U1), 0.0);
    EXPECT_GT(dot(f.torque1, rolling), 0.0);
  }
}

TEST(LubricationSigns, CoRotatingNeighboursResistMoreThanCounterRotating) {
  for (double beta : {1.0, 1.4}) {
    PairKinematics co = pair_along({1, 0, 0}, kA, kA * beta, 0.01 * kA);
    co.W1 = co.W2 = {0, 0, 1.0};
    PairKinematics counter = co;
    counter.W2 = {0, 0, -1.0};
    const PairForce fc = lubrication_force(co, kParams);
    const PairForce fx = lubrication_force(counter, kParams);
    const double dissipation_co = -(dot(fc.torque1, co.W1) + dot(fc.torque2, co.W2));
    const double dissipation_counter = -(dot(fx.torque1, counter.W1) + dot(fx.torque2, counter.W2));
    EXPECT_GT(dissipation_co, dissipation_counter);
    EXPECT_GT(norm(fc.torque1), norm(fx.torque1));
  }
}
