// The exact Newton block of a contact (overdamped/contact_jacobian.hpp) against central
// differences of the end-of-step contact law itself (contact.hpp), in every direction of
// the twelve velocities: sticking, sliding, touching only at the step's end, frictionless;
// with a drift factor M and a normal at the growth geometry that differ from the identity
// and the end's normal. The symmetric blocks the preconditioner is built from must miss it
// (so the test can tell an exact block from an approximate one).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "forces/contact.hpp"
#include "overdamped/contact_jacobian.hpp"
#include "overdamped/resistance_matrix.hpp"
#include "test_support.hpp"

using namespace rheodem;

namespace {
using Vec12 = Eigen::Matrix<double, 12, 1>;

Vec3 part(const Vec12& v, int k) { return {v(k), v(k + 1), v(k + 2)}; }

struct Case {
  ContactParams cp{50000.0, 50000.0 * 2 / 7.0, 1.0};
  double a1 = 0.7, a2 = 0.5, delta = 1e-4, h = 0.1;
  Vec3 n_e = Vec3{1.0, 2.0, 2.0} / 3.0;
  Vec3 n_g;      // the growth geometry's normal: n_e turned by about 1e-2
  Vec3 spring0;  // the spring at the step's start
  Mat3 M = Mat3::identity();
  bool grew = true;
  Vec12 V0 = Vec12::Zero();

  Case() {
    const Vec3 k = Vec3{0.3, -0.2, 0.1};
    n_g = n_e + 1e-2 * cross(k, n_e);
    n_g = n_g / norm(n_g);
    M(0, 1) = 5e-3;  // a drift factor like the midpoint's half affine step, exaggerated
    M(2, 0) = -2e-3;
  }
  // The end's forces and torques [F1, G1, F2, G2] at velocities V relative to the flow.
  Vec12 law(const Vec12& V, bool* sliding = nullptr, Vec3* grown_out = nullptr) const {
    Vec3 grown;
    if (grew) {
      const Vec3 slip = contact_slip(part(V, 0), part(V, 6), part(V, 3), part(V, 9), a1, a2, n_g);
      grown = project_spring(spring0, n_g) + h * (slip - dot(slip, n_g) * n_g);
    }
    if (grown_out) *grown_out = grown;
    PairKinematics k;
    k.r = (a1 + a2 - delta) * n_e + h * (M * (part(V, 0) - part(V, 6)));
    k.a1 = a1;
    k.a2 = a2;
    const ContactResult c = contact_force(k, grown, 0.0, cp);
    if (sliding) *sliding = c.sliding;
    return fixtures::stacked(c.force);
  }
  Vec3 r_end() const { return (a1 + a2 - delta) * n_e + h * (M * (part(V0, 0) - part(V0, 6))); }
};

// The error of the block's products against central differences over random directions,
// relative to the differences (root of the summed squares); `old` the same for the
// symmetric block of add_contact_stiffness.
void compare(Case c, double& exact_error, double& old_error, bool expect_sliding) {
  // The pair keeps its overlap over the step (no normal relative motion at the base).
  const Vec3 rel = c.M * (part(c.V0, 0) - part(c.V0, 6));
  for (int x = 0; x < 3; ++x) c.V0(x) -= dot(rel, c.n_e) * c.n_e[x];
  bool sliding = false;
  Vec3 grown;
  c.law(c.V0, &sliding, &grown);
  ASSERT_EQ(sliding, expect_sliding);
  const Vec3 r = c.r_end();
  const Matrix12 J = contact_newton_block(r, c.a1, c.a2, grown, c.grew, c.n_g, c.M, c.h, c.cp);
  // The symmetric block at the end geometry, with the capped spring.
  PairKinematics k;
  k.r = r;
  k.a1 = c.a1;
  k.a2 = c.a2;
  const ContactResult end = contact_force(k, grown, 0.0, c.cp);
  PairGeometry g;
  g.r = r;
  g.dist = norm(r);
  g.n = r / g.dist;
  g.a1 = c.a1;
  g.a2 = c.a2;
  g.gap = g.dist - (c.a1 + c.a2);
  const Matrix12 S = contact_stiffness_block(g, end.spring, &grown, c.grew, c.h, c.cp);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  double exact2 = 0.0, old2 = 0.0, norm2_fd = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    Vec12 v;
    for (int q = 0; q < 12; ++q) v(q) = gauss(rng);
    const double eps = 1e-6;
    const Vec12 fd = -(c.law(c.V0 + eps * v) - c.law(c.V0 - eps * v)) / (2 * eps);
    exact2 += (fd - J * v).squaredNorm();
    old2 += (fd - S * v).squaredNorm();
    norm2_fd += fd.squaredNorm();
  }
  exact_error = std::sqrt(exact2 / norm2_fd);
  old_error = std::sqrt(old2 / norm2_fd);
}

Vec12 velocities(double scale) {
  Vec12 V;
  V << 0.2, -0.1, 0.05, 0.3, 0.1, -0.2, -0.1, 0.3, 0.0, -0.1, 0.2, 0.1;
  return scale * V;
}
}  // namespace

// Central differences of step 1e-6 move the pair by 1e-7 against an overlap of 1e-4 and
// springs 3x inside or outside the Coulomb limit: no kink falls inside them, and their
// error (third derivative times eps^2, rounding k_n delta 1e-16 / eps) is below 1e-7 of
// the product. A block off by the drift factor M (5e-3) or by the turn of the normal
// (1e-2) is off by more than 1e-4; the symmetric blocks are off by more than 1e-3.
constexpr double kExact = 1e-6;

TEST(ContactJacobian, SlidingContactMatchesTheEndOfStepLawInEveryDirection) {
  Case c;
  const Vec3 t0 = Vec3{2.0, -1.0, 0.0} / std::sqrt(5.0);
  c.spring0 = (0.9 * c.cp.mu * c.cp.k_n * c.delta / c.cp.k_t) * t0;
  c.V0 = velocities(0.01);
  for (int x = 0; x < 3; ++x) c.V0(x) += 0.05 * t0[x];  // a slip along the spring: it slides
  double exact, old;
  compare(c, exact, old, true);
  EXPECT_LT(exact, kExact);
  EXPECT_GT(old, 1e-3);
}

TEST(ContactJacobian, SlidingContactWhoseSpringGrewFromZero) {
  // A contact new in the step: its spring is the step's slip alone, its direction turns
  // with every velocity.
  Case c;
  c.V0 = velocities(1.0);
  double exact, old;
  compare(c, exact, old, true);
  EXPECT_LT(exact, kExact);
  EXPECT_GT(old, 1e-3);
}

TEST(ContactJacobian, StickingContactMatchesTheEndOfStepLawInEveryDirection) {
  Case c;
  const Vec3 t0 = Vec3{2.0, -1.0, 0.0} / std::sqrt(5.0);
  c.spring0 = (0.3 * c.cp.mu * c.cp.k_n * c.delta / c.cp.k_t) * t0;
  c.V0 = velocities(1e-3);
  double exact, old;
  compare(c, exact, old, false);
  EXPECT_LT(exact, kExact);
  EXPECT_GT(old, 1e-4);
}

TEST(ContactJacobian, ContactThatTouchesOnlyAtTheStepsEndHasNoSpringToTurn) {
  Case c;
  c.grew = false;
  c.V0 = velocities(0.01);
  double exact, old;
  compare(c, exact, old, false);
  EXPECT_LT(exact, kExact);
}

TEST(ContactJacobian, FrictionlessContactKeepsNoTangentialStiffness) {
  Case c;
  c.cp.mu = 0.0;
  c.V0 = velocities(0.01);
  double exact, old;
  compare(c, exact, old, true);  // (the law caps every spring at zero: "sliding")
  EXPECT_LT(exact, kExact);
  // The only terms the symmetric block drops are M's and the normal's turn.
  EXPECT_GT(old, 1e-3);
  EXPECT_LT(old, 2e-2);
}
