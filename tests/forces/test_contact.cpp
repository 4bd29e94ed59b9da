// Cundall-Strack contacts: normal force, spring growth, Coulomb cap, torques about
// each centre, the spring kept tangent as the pair rotates, the optional dashpots, and
// history that survives neighbour-list rebuilds and is forgotten when a contact opens.
#include <gtest/gtest.h>

#include <cmath>

#include "forces/contact.hpp"
#include "forces/lubrication.hpp"
#include "neighbours/pair_list.hpp"
#include "overdamped/contact_resistance.hpp"
#include "state/contact_history.hpp"
#include "neighbours/spatial_order.hpp"

using namespace rheodem;

namespace {
constexpr double kA = 0.5;
const ContactParams kParams{50000.0, 50000.0 * 2.0 / 7.0, 1.0};

PairKinematics touching(double delta, const Vec3& n = {1, 0, 0}, double a2 = 1.4 * kA) {
  PairKinematics k;
  k.a1 = kA;
  k.a2 = a2;
  k.r = (kA + a2 - delta) * n;
  return k;
}
}  // namespace

TEST(Contact, NormalForceIsStiffnessTimesOverlap) {
  const double delta = 1e-4;
  const ContactResult c = contact_force(touching(delta), {}, 1e-4, kParams);
  EXPECT_NEAR(c.force.force1.x, kParams.k_n * delta, 1e-9 * kParams.k_n * delta);
  EXPECT_EQ(c.force.force1.y, 0.0);
  EXPECT_EQ(norm(c.spring), 0.0);
  EXPECT_FALSE(c.sliding);
}

TEST(Contact, SpringGrowsWithSlipAndOpposesIt) {
  const double delta = 1e-3, dt = 1e-4, v = 0.01;
  PairKinematics k = touching(delta);
  k.U1 = {0.05, v, 0};  // the normal part of the slip must not enter the spring
  Vec3 u;
  const int steps = 20;
  ContactResult c;
  for (int s = 0; s < steps; ++s) {
    c = contact_force(k, u, dt, kParams);
    u = c.spring;
  }
  EXPECT_NEAR(u.y, steps * v * dt, 1e-15);
  EXPECT_NEAR(u.x, 0.0, 1e-18);
  EXPECT_FALSE(c.sliding);
  EXPECT_NEAR(c.force.force1.y, -kParams.k_t * steps * v * dt, 1e-9);
  // Torques are those of the tangential force applied at the contact point.
  const Vec3 n{1, 0, 0};
  const Vec3 f = c.force.force1;
  EXPECT_LT(norm(c.force.torque1 - cross(-k.a1 * n, f)), 1e-12);
  EXPECT_LT(norm(c.force.torque2 - cross(k.a2 * n, -f)), 1e-12);
}

TEST(Contact, RotationDrivesTheSpringThroughTheSurfaceVelocity) {
  PairKinematics k = touching(1e-3);
  k.W1 = {0, 0, 2.0};  // surface of 1 at the contact moves along -y
  const ContactResult c = contact_force(k, {}, 1e-4, kParams);
  EXPECT_NEAR(c.spring.y, -k.a1 * 2.0 * 1e-4, 1e-15);
  EXPECT_LT(dot(c.force.torque1, k.W1), 0.0) << "friction opposes the rotation";
}

TEST(Contact, CoulombLimitCapsTheTangentialForceAndSlides) {
  const double delta = 1e-4, dt = 1e-3;
  PairKinematics k = touching(delta);
  k.U1 = {0, 0, 5.0};
  const ContactResult c = contact_force(k, {}, dt, kParams);
  EXPECT_TRUE(c.sliding);
  const double ft = std::hypot(c.force.force1.y, c.force.force1.z);
  EXPECT_NEAR(ft, kParams.mu * kParams.k_n * delta, 1e-9 * kParams.k_n * delta);
  EXPECT_LT(c.force.force1.z, 0.0);
  EXPECT_NEAR(kParams.k_t * norm(c.spring), kParams.mu * kParams.k_n * delta, 1e-9);
}

TEST(Contact, DashpotsResistTheRelativeVelocityAndStopAtTheCoulombLimit) {
  // F1 gains -gamma_n (v.n) n - gamma_t s_t, applied at the contact point (torques
  // -a1 n x F and a2 n x (-F)), v = U1 - U2 and s_t the tangential slip: the same force as
  // the linear pair law with the dashpot's resistance scalars, which is what the
  // inertialess integrator enters into its matrix.
  ContactParams p = kParams;
  p.gamma_n = 3.0;
  p.gamma_t = 1.2;
  const Vec3 n = Vec3{1, 2, -2} / 3.0;
  const double delta = 1e-3;
  PairKinematics k = touching(delta, n);
  k.U1 = {0.3, -0.1, 0.2};
  k.U2 = {-0.2, 0.4, 0.1};
  k.W1 = {1.0, 0.5, -0.3};
  k.W2 = {-0.4, 0.2, 0.8};
  const Vec3 spring = 1e-5 * cross(n, Vec3{0, 0, 1});  // inside the Coulomb cone
  const ContactResult with = contact_force(k, spring, 0.0, p);
  const ContactResult without = contact_force(k, spring, 0.0, kParams);
  ASSERT_FALSE(with.sliding);
  const Vec3 v = k.U1 - k.U2;
  const Vec3 slip = v - cross(k.a1 * k.W1 + k.a2 * k.W2, n);
  const Vec3 st = slip - dot(slip, n) * n;
  const Vec3 f = -p.gamma_n * dot(v, n) * n - p.gamma_t * st;
  const Vec3 df = with.force.force1 - without.force.force1;
  EXPECT_LT(norm(df - f), 1e-14 * norm(f));
  EXPECT_LT(norm(with.force.torque1 - without.force.torque1 - cross(-k.a1 * n, f - dot(f, n) * n)), 1e-14);
  EXPECT_LT(norm(with.force.torque2 - without.force.torque2 - cross(k.a2 * n, -(f - dot(f, n) * n))), 1e-14);
  const PairForce law = pair_resistance_force(k, n, contact_resistance_scalars(k.a1, k.a2, p.gamma_n, p.gamma_t), 1.0);
  EXPECT_LT(norm(law.force1 - df), 1e-13 * norm(df));
  EXPECT_LT(norm(law.torque1 - (with.force.torque1 - without.force.torque1)), 1e-13);
  EXPECT_LT(norm(law.torque2 - (with.force.torque2 - without.force.torque2)), 1e-13);
  // A spring at the Coulomb limit slides: only the normal dashpot acts.
  const Vec3 capped = (p.mu * p.k_n * delta / p.k_t) * cross(n, Vec3{0, 0, 1}) / norm(cross(n, Vec3{0, 0, 1}));
  const ContactResult sliding = contact_force(k, capped, 0.0, p);
  const ContactResult sliding0 = contact_force(k, capped, 0.0, kParams);
  EXPECT_LT(norm(sliding.force.force1 - sliding0.force.force1 + p.gamma_n * dot(v, n) * n), 1e-14);
  EXPECT_EQ(sliding.force.torque1, sliding0.force.torque1);
  // Approaching pairs are pushed apart, separating ones held together.
  PairKinematics approach = touching(delta, n);
  approach.U1 = -0.1 * n;
  EXPECT_GT(dot(contact_force(approach, {}, 0.0, p).force.force1, n), p.k_n * delta);
}

TEST(Contact, FrictionlessContactsHaveNoTangentialForce) {
  ContactParams p = kParams;
  p.mu = 0.0;
  PairKinematics k = touching(1e-4);
  k.U1 = {0, 0.3, 0};
  k.W2 = {0.2, 0.1, 0};
  const ContactResult c = contact_force(k, {0, 1e-6, 0}, 1e-4, p);
  EXPECT_EQ(c.force.force1.y, 0.0);
  EXPECT_EQ(c.force.force1.z, 0.0);
  EXPECT_EQ(norm(c.force.torque1), 0.0);
}

TEST(Contact, SpringIsKeptTangentAndItsLengthKeptAsThePairRotates) {
  const Vec3 u{0, 3e-5, 0};
  for (double angle : {0.01, 0.3, 1.0}) {
    const Vec3 n{std::cos(angle), std::sin(angle), 0};
    const Vec3 p = project_spring(u, n);
    EXPECT_NEAR(dot(p, n), 0.0, 1e-20);
    EXPECT_NEAR(norm(p), norm(u), 1e-18);
    EXPECT_GT(dot(p, u), 0.0);
  }
}

TEST(ContactHistory, SurvivesARebuildWithDifferentPairOrder) {
  // Four particles; pair (0,2) touches and carries a spring.
  const Box box = Box::triclinic(10, 10, 10);
  std::vector<Vec3> x = {{-4.9, 0, 0}, {3, 3, 3}, {4.0, 0, 0}, {0, -4, 2}};
  const std::vector<double> r = {0.5, 0.5, 0.55, 0.7};
  // x0 and x2 touch across the periodic boundary (distance 1.1 - 0.05).
  x[2] = {4.05 - 0.0, 0, 0};
  NeighbourList nl(0.025, 0.2);
  nl.build(box, x, r);
  ContactHistory h;
  h.resize(nl.pairs().size());
  int p02 = -1;
  for (int q = nl.pairs().first[0]; q < nl.pairs().first[1]; ++q)
    if (nl.pairs().partner[q] == 2) p02 = q;
  ASSERT_GE(p02, 0);
  h.spring[p02] = {0, 1e-5, -2e-5};
  h.touching[p02] = 1;
  h.sliding[p02] = 1;
  const PairList old = nl.pairs();
  // Move particle 3 near particle 0 so the new list gains a pair and changes order.
  x[3] = {-4.9, 1.0, 0.2};
  nl.build(box, x, r);
  ASSERT_NE(nl.pairs().size(), old.size());
  const ContactHistory moved = transfer_history(old, h, nl.pairs());
  int found = 0;
  for (int q = nl.pairs().first[0]; q < nl.pairs().first[1]; ++q)
    if (nl.pairs().partner[q] == 2) {
      ++found;
      EXPECT_EQ(moved.spring[q].y, 1e-5);
      EXPECT_EQ(moved.spring[q].z, -2e-5);
      EXPECT_EQ(moved.touching[q], 1);
      EXPECT_EQ(moved.sliding[q], 1);
    } else {
      EXPECT_EQ(norm(moved.spring[q]), 0.0);
    }
  EXPECT_EQ(found, 1);
  // And through a checkpoint-style store / restore.
  ContactHistory restored;
  const std::vector<int> ids = {0, 1, 2, 3};
  EXPECT_EQ(restore_contacts(nl.pairs(), stored_contacts(nl.pairs(), moved, ids), ids, restored), 0);
  EXPECT_EQ(restored.spring, moved.spring);
}

TEST(ContactHistory, ASortThatSwapsThePairKeepsTheSameSpringAndForces) {
  // Pair (0, 2) touches with a spring; reversing the storage order makes the pair
  // (1, 3) with the old particle 2 first: the spring must flip sign, and the contact
  // force and torques on each physical particle must not change at all.
  const Box box = Box::triclinic(10, 10, 10);
  const std::vector<Vec3> x = {{-0.55, 0.02, 0}, {3, 3, 3}, {0.5, 0, 0.01}, {0, -4, 2}};
  const std::vector<double> r = {0.5, 0.5, 0.7, 0.7};
  NeighbourList nl(0.025, 0.2);
  nl.build(box, x, r);
  ContactHistory h;
  h.resize(nl.pairs().size());
  ASSERT_EQ(nl.pairs().first[1] - nl.pairs().first[0], 1);
  const int p02 = nl.pairs().first[0];
  ASSERT_EQ(nl.pairs().partner[p02], 2);
  const Vec3 n = (x[0] - x[2]) / norm(x[0] - x[2]);
  Vec3 u{0, 2e-5, -1e-5};
  u = u - dot(u, n) * n;
  h.spring[p02] = u;
  h.touching[p02] = 1;

  const std::vector<int> order = {3, 2, 1, 0};
  const std::vector<int> new_index = inverse_permutation(order);
  std::vector<Vec3> y(4);
  std::vector<double> ry(4);
  for (int k = 0; k < 4; ++k) {
    y[k] = x[order[k]];
    ry[k] = r[order[k]];
  }
  const PairList old = nl.pairs();
  NeighbourList sorted(0.025, 0.2);
  sorted.build(box, y, ry);
  const ContactHistory moved = transfer_history(old, h, sorted.pairs(), new_index);
  const int q = sorted.pairs().first[1];  // pair (1, 3): old particles 2 and 0
  ASSERT_EQ(sorted.pairs().partner[q], 3);
  EXPECT_EQ(moved.touching[q], 1);
  EXPECT_EQ(moved.spring[q], -1.0 * u);

  const ContactParams cp{5e4, 5e4 * 2.0 / 7.0, 1.0};
  PairKinematics k_old, k_new;
  k_old.r = x[0] - x[2];
  k_old.a1 = r[0];
  k_old.a2 = r[2];
  k_new.r = y[1] - y[3];
  k_new.a1 = ry[1];
  k_new.a2 = ry[3];
  const ContactResult before = contact_force(k_old, u, 0.0, cp);
  const ContactResult after = contact_force(k_new, moved.spring[q], 0.0, cp);
  EXPECT_LT(norm(after.force.force1 + before.force.force1), 1e-12 * norm(before.force.force1));
  EXPECT_LT(norm(after.force.torque1 - before.force.torque2), 1e-12 * norm(before.force.torque2));
  EXPECT_LT(norm(after.force.torque2 - before.force.torque1), 1e-12 * norm(before.force.torque1));
  // And stored by id, restored into the sorted storage.
  const std::vector<int> ids_before = {0, 1, 2, 3};
  const std::vector<int> ids_after = order;  // storage k holds id order[k]
  ContactHistory restored;
  EXPECT_EQ(restore_contacts(sorted.pairs(), stored_contacts(old, h, ids_before),
                             inverse_permutation(ids_after), restored),
            0);
  EXPECT_EQ(restored.spring, moved.spring);
}
