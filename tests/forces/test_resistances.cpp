// Scalar resistances against their closed forms, Jeffrey & Onishi's equal-sphere
// coefficients, pair symmetry, and the identities that make rigid rotation force-free.
#include <gtest/gtest.h>

#include <cmath>

#include "core/constants.hpp"
#include "forces/lubrication.hpp"
#include "forces/resistances.hpp"

using namespace rheodem;

namespace {
// The appendix formulas typed independently (YC12 with beta^2, see MODEL.md).
Resistances closed_form(double a1, double a2, double xi) {
  const double b = a2 / a1, L = std::log(1.0 / xi), pi = 3.14159265358979323846;
  Resistances r;
  r.XA11 = 6 * pi * a1 * (2 * b * b / std::pow(1 + b, 3) / xi + b * (1 + 7 * b + b * b) / (5 * std::pow(1 + b, 3)) * L);
  r.YA11 = 6 * pi * a1 * (4 * b * (2 + b + 2 * b * b) / (15 * std::pow(1 + b, 3)) * L);
  r.YB11 = -4 * pi * a1 * a1 * (b * (4 + b) / (5 * std::pow(1 + b, 2)) * L);
  const double bi = 1 / b;
  r.YB21 = -4 * pi * a2 * a2 * (bi * (4 + bi) / (5 * std::pow(1 + bi, 2)) * L);
  r.YC11 = 8 * pi * a1 * a1 * a1 * (2 * b / (5 * (1 + b)) * L);
  r.YC12 = 8 * pi * a1 * a1 * a1 * (b * b / (10 * (1 + b)) * L);
  return r;
}

void expect_close(double a, double b, double rel) { EXPECT_NEAR(a, b, rel * std::abs(b)) << a << " vs " << b; }
}  // namespace

TEST(Resistances, MatchClosedFormsForSeveralBetaAndXi) {
  for (double beta : {1.0, 1.4, 1.0 / 1.4, 2.5})
    for (double xi : {1e-4, 1e-3, 1e-2, 0.05}) {
      const double a1 = 0.5, a2 = 0.5 * beta;
      const Resistances got = lubrication_resistances(a1, a2, xi);
      const Resistances want = closed_form(a1, a2, xi);
      expect_close(got.XA11, want.XA11, 1e-13);
      expect_close(got.YA11, want.YA11, 1e-13);
      expect_close(got.YB11, want.YB11, 1e-13);
      expect_close(got.YB21, want.YB21, 1e-13);
      expect_close(got.YC11, want.YC11, 1e-13);
      expect_close(got.YC12, want.YC12, 1e-13);
    }
}

TEST(Resistances, EqualSpheresReduceToJeffreyOnishiCoefficients) {
  const double a = 0.7, xi = 1e-3, L = std::log(1.0 / xi);
  const Resistances r = lubrication_resistances(a, a, xi);
  // XA11 = 6 pi a (1/(4 xi) + 9/40 ln(1/xi)); YA11 1/6, YB11 -1/4, YC11 1/5, YC12 1/20 of ln(1/xi).
  expect_close(r.XA11 / (6 * kPi * a), 0.25 / xi + 9.0 / 40.0 * L, 1e-14);
  expect_close(r.YA11 / (6 * kPi * a * L), 1.0 / 6.0, 1e-14);
  expect_close(r.YB11 / (4 * kPi * a * a * L), -0.25, 1e-14);
  expect_close(r.YB21 / (4 * kPi * a * a * L), -0.25, 1e-14);
  expect_close(r.YC11 / (8 * kPi * a * a * a * L), 0.2, 1e-14);
  expect_close(r.YC12 / (8 * kPi * a * a * a * L), 0.05, 1e-14);
}

TEST(Resistances, PairSymmetryUnderExchange) {
  const double a1 = 0.5, a2 = 0.7, xi = 2e-3;
  const Resistances r12 = lubrication_resistances(a1, a2, xi);
  const Resistances r21 = lubrication_resistances(a2, a1, xi);
  expect_close(r12.XA11, r21.XA11, 1e-13);
  expect_close(r12.YA11, r21.YA11, 1e-13);
  expect_close(r12.YB21, r21.YB11, 1e-13);
  expect_close(r12.YC12, r21.YC12, 1e-13);
}

TEST(Resistances, RigidRotationIdentitiesHoldForUnequalSpheres) {
  for (double beta : {1.0, 1.4, 1.0 / 1.4, 3.0}) {
    const double a1 = 0.5, a2 = 0.5 * beta, xi = 1e-3;
    const Resistances r = lubrication_resistances(a1, a2, xi);
    // Force-free: |YB11| + |YB21| = YA11 (a1 + a2); torque-free: |YB11| (a1 + a2) = YC11 + YC12.
    expect_close(-r.YB11 - r.YB21, r.YA11 * (a1 + a2), 1e-13);
    expect_close(-r.YB11 * (a1 + a2), r.YC11 + r.YC12, 1e-13);
  }
}

TEST(Lubrication, EqualSphereSqueezeLimit) {
  // F = (3/2) pi eta_f a^2 v / h to leading order; the next term is 9/10 xi ln(1/xi).
  const double a = 0.5, eta = 0.1, v = 0.3;
  LubricationParams p{eta, 0.05 * a, 1e-9 * a};
  for (double h : {1e-3 * a, 1e-4 * a, 1e-5 * a}) {
    PairKinematics k;
    k.a1 = k.a2 = a;
    k.r = {2 * a + h, 0, 0};
    k.U1 = {-v / 2, 0, 0};  // closing speed v
    k.U2 = {v / 2, 0, 0};
    const PairForce f = lubrication_force(k, p);
    const double lead = 1.5 * kPi * eta * a * a * v / h;
    const double xi = h / a;
    EXPECT_GT(f.force1.x, 0.0) << "an approaching pair is pushed apart";
    EXPECT_NEAR(f.force1.x / lead, 1.0, 1.2 * 0.9 * xi * std::log(1 / xi) + 1e-12);
    EXPECT_NEAR(f.force1.y, 0.0, 1e-12 * lead);
  }
}

TEST(Lubrication, CutoffAndMinimumGap) {
  const double a = 0.5, eta = 0.1;
  LubricationParams p{eta, 0.05 * a, 0.001 * a};
  auto force_at = [&](double h) {
    PairKinematics k;
    k.a1 = a;
    k.a2 = 1.4 * a;
    k.r = {0, 2.4 * a + h, 0};
    k.U2 = {0.1, 0.2, -0.05};
    k.W1 = {0.3, 0, 0.1};
    return lubrication_force(k, p);
  };
  EXPECT_EQ(norm(force_at(1.0001 * p.h_cut).force1), 0.0);
  EXPECT_EQ(norm(force_at(1.0001 * p.h_cut).torque1), 0.0);
  EXPECT_GT(norm(force_at(0.9999 * p.h_cut).force1), 0.0);
  // Below h_min the resistance no longer grows: the same as at h_min (overlap included).
  const PairForce at_min = force_at(p.h_min);
  for (double h : {0.5 * p.h_min, 0.0, -0.01 * a}) {
    const PairForce f = force_at(h);
    // Only the geometry's lever arm (not the resistances) changes with h.
    EXPECT_NEAR(f.force1.y, at_min.force1.y, 1e-12 * std::abs(at_min.force1.y));
  }
}

TEST(Resistances, TabulatedCoefficientsReproduceEveryResistance) {
  // The pair loop uses radius-only coefficients times 1/xi and ln(1/xi); they must give
  // the same resistances as the closed forms, for both orders of the pair.
  for (double a1 : {0.5, 0.7, 1.3})
    for (double a2 : {0.5, 0.7, 2.0})
      for (double xi : {2e-3, 0.01, 0.05}) {
        const double L = std::log(1.0 / xi);
        const Resistances r = lubrication_resistances(a1, a2, xi);
        const LubricationCoefficients c = lubrication_coefficients(a1, a2);
        const double tol = 1e-14;
        EXPECT_NEAR((c.xa_sq / xi + c.xa_log * L) / r.XA11, 1.0, tol);
        EXPECT_NEAR(c.ya * L / r.YA11, 1.0, tol);
        EXPECT_NEAR(-c.yb11 * L / r.YB11, 1.0, tol);
        EXPECT_NEAR(-c.yb21 * L / r.YB21, 1.0, tol);
        EXPECT_NEAR(c.yc11 * L / r.YC11, 1.0, tol);
        EXPECT_NEAR(c.yc12 * L / r.YC12, 1.0, tol);
        EXPECT_NEAR(c.yc22 * L / yc11_resistance(a2, a1, L), 1.0, tol);
        EXPECT_NEAR(c.inv_mean_radius * 0.5 * (a1 + a2), 1.0, tol);
        const LubricationTable table({a1, a2});
        EXPECT_EQ(table(0, 1).xa_sq, c.xa_sq);
        EXPECT_EQ(table(1, 0).xa_sq, lubrication_coefficients(a2, a1).xa_sq);
      }
}
