// The springs of contacts that the implicit step's growth geometry shows open
// (overdamped/spring_growth.hpp): a contact touching at the step's start, slightly open at
// the midpoint the predictor moved it to, keeps its tangential spring and its rolling
// spring, each rotated into the midpoint's tangent plane and grown by h times the slip
// there, where the pair loop alone forgets both; pairs the pair loop saw touching, and
// pairs that did not touch at the start, are left as the pair loop left them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "forces/interactions.hpp"
#include "forces/pair_geometry.hpp"
#include "neighbours/pair_list.hpp"
#include "overdamped/spring_growth.hpp"

using namespace rheodem;

TEST(SpringGrowth, AContactOpenAtTheMidpointKeepsItsSpringsAndGrowsThemWithTheSlipThere) {
  const double a = 0.5, h = 1.0;
  const Box box = Box::triclinic(20, 20, 20);
  // Pair A (particles 0, 1): overlap 1e-7 at the start; at g turned by 1e-3 rad and open
  // by 1e-7, as a straight-line predictor leaves a turning pair. Pair B (2, 3): touching
  // at both. Pair C (4, 5): 0.01 apart at both (within the list's reach, never touching).
  Particles start;
  start.add({5, 5, 5}, a, 0, 1.0);
  start.add({5 + 1 - 1e-7, 5, 5}, a, 0, 1.0);
  start.add({5, 12, 5}, a, 0, 1.0);
  start.add({5 + 1 - 1e-6, 12, 5}, a, 0, 1.0);
  start.add({12, 5, 5}, a, 0, 1.0);
  start.add({12 + 1.01, 5, 5}, a, 0, 1.0);
  Particles g = start;
  const double d = 1 + 1e-7, theta = 1e-3;
  g.position[1] = Vec3{5 + d * std::cos(theta), 5 + d * std::sin(theta), 5};
  for (std::size_t i = 0; i < g.size(); ++i) {
    g.velocity[i] = Vec3{1e-4 * double(i), 1e-3 * double(i % 2), -2e-4};
    g.angular_velocity[i] = Vec3{0, 0, 1e-3 * (1.0 + double(i))};
  }
  NeighbourList nl(0.05, 0.05);
  nl.build(box, start.position, start.radius);
  const PairList& list = nl.pairs();
  ASSERT_EQ(list.size(), 3);

  InteractionSettings growth;
  growth.lubrication = false;
  growth.contact = ContactParams{50000.0, 50000.0 * 2.0 / 7.0, std::numeric_limits<double>::infinity()};
  growth.contact.k_r = 0.1 * growth.contact.k_n;
  growth.contact.mu_r = std::numeric_limits<double>::infinity();
  growth.simd_lanes = false;
  const ImposedFlow flow = ImposedFlow::simple_shear(0.001);

  // The start's history: pairs A and B with springs tangent to their normals (along z).
  ContactHistory history;
  history.resize(list.size());
  history.of(PairStateSlot::rolling_spring).assign(std::size_t(list.size()), Vec3{});
  std::vector<char> start_touching(std::size_t(list.size()), 0);
  int pair_a = -1, pair_b = -1;
  for_each_listed_pair(box, start, list, [&](const PairGeometry& e) {
    start_touching[std::size_t(e.q)] = e.touching();
    if (!e.touching()) return;
    history.touching[std::size_t(e.q)] = 1;
    history.spring[std::size_t(e.q)] = Vec3{0, 0, 2e-7};
    history.of(PairStateSlot::rolling_spring)[std::size_t(e.q)] = Vec3{0, 3e-7, 0};
    (e.i == 0 || e.j == 0 ? pair_a : pair_b) = e.q;
  });
  ASSERT_GE(pair_a, 0);
  ASSERT_GE(pair_b, 0);

  // The growth pass at g: it sees A open and forgets its springs.
  ContactHistory grown = history;
  Particles at_g = g;
  PairBuffers buffers;
  compute_forces(box, flow, list, growth, h, at_g, grown, buffers);
  EXPECT_EQ(grown.touching[std::size_t(pair_a)], 0);
  EXPECT_EQ(norm(grown.spring[std::size_t(pair_a)]), 0.0);
  const ContactHistory after_pair_loop = grown;

  EXPECT_EQ(grow_springs_of_pairs_open_at(box, flow, g, list, start_touching, history, h, growth, grown), 1);
  // A: its start springs grown by h times the slip at g, tangent to g's normal.
  int owner = 0;
  for (int i = 0; i < int(g.size()); ++i)
    if (pair_a >= list.first[i] && pair_a < list.first[i + 1]) owner = i;
  const PairGeometry e = listed_pair_geometry(box, g, list, owner, pair_a);
  ASSERT_GT(e.gap, 0.0);
  const std::size_t i = std::size_t(e.i), j = std::size_t(e.j);
  const Vec3 slip = g.velocity[i] - g.velocity[j] - cross(a * g.angular_velocity[i] + a * g.angular_velocity[j], e.n);
  const Vec3 spring0{0, 0, 2e-7};  // tangent to n_g already (n_g lies in the xy plane)
  const Vec3 want = spring0 + h * (slip - dot(slip, e.n) * e.n);
  const Vec3 got = grown.spring[std::size_t(pair_a)];
  EXPECT_NEAR(norm(got - want), 0.0, 1e-12 * norm(want));
  EXPECT_GT(norm(want - spring0), 1e-4);  // the slip's growth is in it, not only the start's
  EXPECT_EQ(grown.touching[std::size_t(pair_a)], 1);
  // Its rolling spring: turned into g's tangent plane (its length kept) and grown by
  // h R (W_i - W_j) x n.
  const double R = a * a / (a + a);
  const Vec3 xi0{0, 3e-7, 0};
  const Vec3 xi_t = xi0 - dot(xi0, e.n) * e.n;
  const Vec3 v_r = R * cross(g.angular_velocity[i] - g.angular_velocity[j], e.n);
  const Vec3 want_roll = (norm(xi0) / norm(xi_t)) * xi_t + h * (v_r - dot(v_r, e.n) * e.n);
  EXPECT_NEAR(norm(grown.of(PairStateSlot::rolling_spring)[std::size_t(pair_a)] - want_roll), 0.0,
              1e-12 * norm(want_roll));
  // B and C as the pair loop left them.
  for (int q : {pair_b, 3 - pair_a - pair_b}) {
    EXPECT_EQ(grown.spring[std::size_t(q)], after_pair_loop.spring[std::size_t(q)]) << q;
    EXPECT_EQ(grown.touching[std::size_t(q)], after_pair_loop.touching[std::size_t(q)]) << q;
    EXPECT_EQ(grown.of(PairStateSlot::rolling_spring)[std::size_t(q)],
              after_pair_loop.of(PairStateSlot::rolling_spring)[std::size_t(q)])
        << q;
  }
  EXPECT_EQ(grown.touching[std::size_t(pair_b)], 1);
}
