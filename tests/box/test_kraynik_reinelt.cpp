// Unbounded extensional strain: lattice reduction, the Kraynik-Reinelt cells (planar and
// generalised), the neighbour list in their reduced triclinic cells against brute force
// in the unreduced frame, affine motion and the Einstein Trouton ratios through many
// remaps, and a remapping cell against a plain deforming cell of the same lattice.
#include <gtest/gtest.h>

#include "forces/pair_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "box/boundaries.hpp"
#include "box/kraynik_reinelt.hpp"
#include "box/lattice_reduction.hpp"
#include "box/matrix_exponential.hpp"
#include "state/wrap.hpp"
#include "core/constants.hpp"
#include "neighbours/pair_list.hpp"
#include "sim/simulation.hpp"
#include "state/contact_history.hpp"
#include "test_support.hpp"

using namespace rheodem;

namespace {

constexpr double kGoldenStrain = 0.96242365011920689;  // ln((3 + sqrt5) / 2)

Mat3 flow_gradient(FlowKind k) { return preset_gradient(k); }

// H^-1 G H' for two bases of (supposedly) one lattice: integer with det +-1 if they are.
double distance_from_unimodular(const Mat3& h, const Mat3& h2) {
  const Mat3 c = inverse(h) * h2;
  double worst = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) worst = std::max(worst, std::abs(c(i, j) - std::round(c(i, j))));
  return std::max(worst, std::abs(std::abs(determinant(c)) - 1.0));
}

Mat3 unreduced_lattice(const Mat3& h0, const Mat3& g, double strain) {
  return matrix_exponential(strain * g) * h0;
}

}  // namespace

TEST(LatticeReduction, ReturnsAShorterBasisOfTheSameLattice) {
  // A cube sheared and stretched by integer combinations into a long thin basis.
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> coef(-4, 4), axis(0, 2), other(1, 2);
  for (int trial = 0; trial < 200; ++trial) {
    IntMat3 u = int_identity();
    for (int k = 0; k < 6; ++k) {  // random elementary column operations: column i += c column j
      const int i = axis(rng), j = (i + other(rng)) % 3;
      IntMat3 e = int_identity();
      e[j][i] = coef(rng);
      u = u * e;
    }
    ASSERT_EQ(determinant(u), 1);
    const Mat3 cube = Box::triclinic(3.0, 3.5, 4.0, 0.3, -0.2, 0.1).lattice();
    const Mat3 skewed = cube * to_real(u);
    const ReducedBasis r = reduce_lattice(skewed);
    EXPECT_EQ(determinant(r.transform), 1);
    // Exactly the input times its integer transform ...
    const Mat3 product = skewed * to_real(r.transform);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(r.lattice(i, j), product(i, j), 1e-9);
    // ... of the same lattice as the unskewed cell, and as wide as it (its widths are
    // optimal to within the tilt: at least 95 % of the cube's thinnest).
    EXPECT_LT(distance_from_unimodular(cube, r.lattice), 1e-9);
    EXPECT_GT(smallest_plane_width(r.lattice), 0.95 * smallest_plane_width(cube));
    EXPECT_NEAR(determinant(r.lattice), determinant(cube), 1e-9);
    // Reducing again changes nothing.
    const ReducedBasis again = reduce_lattice(r.lattice);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_EQ(again.transform[i][j], i == j ? 1 : 0);
  }
}

TEST(KraynikReinelt, PlanarLatticeHasTheKraynikReineltAngleAndPeriod) {
  // Planar extension here stretches y and compresses x.
  const KraynikReineltLattice l = kraynik_reinelt_lattice(KraynikReineltFamily::planar,
                                                          flow_gradient(FlowKind::planar));
  ASSERT_EQ(l.units.size(), 1u);
  EXPECT_NEAR(l.units[0].y, kGoldenStrain, 1e-15);
  EXPECT_NEAR(l.units[0].x, -kGoldenStrain, 1e-15);
  EXPECT_NEAR(determinant(l.shape), 1.0, 1e-14);
  // Both in-plane lattice vectors make atan((sqrt5 - 1)/2) = 31.7175 deg with an axis of
  // the flow, the first with the stretching axis.
  const double angle = std::atan2(std::abs(l.shape(0, 0)), std::abs(l.shape(1, 0))) * 180.0 / kPi;
  EXPECT_NEAR(angle, 31.717474411461005, 1e-9);
  // One period maps the lattice onto itself to machine precision: H0^-1 exp(G t_p) H0 is
  // the integer matrix [[2,1,0],[1,1,0],[0,0,1]].
  const Mat3 c = inverse(l.shape) * unreduced_lattice(l.shape, flow_gradient(FlowKind::planar), kGoldenStrain);
  const double expected[3][3] = {{2, 1, 0}, {1, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(c(i, j), expected[i][j], 4e-15);
  // The deformation repeats its cells with the period (compared inside a period: the
  // starting square prism itself has three equal lattice lengths, so the choice
  // among its equally short bases is arbitrary).
  const Box b0(10.0 * l.shape);
  const KraynikReineltDeformation d(b0, flow_gradient(FlowKind::planar), l.units);
  for (double offset : {0.3, 0.7}) {
    const Mat3 start = d.box_at(offset).lattice();
    for (int period = 1; period <= 12; ++period) {
      const Mat3 h = d.box_at(period * kGoldenStrain + offset).lattice();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(h(i, j), start(i, j), 1e-11) << "period " << period;
    }
  }
}

TEST(KraynikReinelt, GeneralisedUnitsAreCommutingAutomorphisms) {
  const KraynikReineltLattice l = generalised_kraynik_reinelt();
  ASSERT_EQ(l.units.size(), 2u);
  // Traceless logs (det 1), equal lengths 2.0503 at 60 degrees.
  for (const Vec3& u : l.units) {
    EXPECT_NEAR(u.x + u.y + u.z, 0.0, 1e-14);
    EXPECT_NEAR(norm(u), 2.050277409762049, 1e-12);
  }
  EXPECT_NEAR(dot(l.units[0], l.units[1]) / norm2(l.units[0]), 0.5, 1e-12);
  // H0 is a rotated cube, and each unit's stretch is an integer matrix on it: M1 and M2.
  const Mat3 gram = transpose(l.shape) * l.shape;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(gram(i, j), i == j ? 1.0 : 0.0, 1e-14);
  const double m1[3][3] = {{1, 1, 1}, {1, 2, 2}, {1, 2, 3}};
  const double m2[3][3] = {{1, 0, 1}, {0, 2, 1}, {1, 1, 2}};  // 3 I - 5 M1 + M1^2
  for (int k = 0; k < 2; ++k) {
    Mat3 g;
    for (int a = 0; a < 3; ++a) g(a, a) = l.units[k][a];
    const Mat3 c = inverse(l.shape) * unreduced_lattice(l.shape, g, 1.0);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(c(i, j), (k == 0 ? m1 : m2)[i][j], 1e-13);
  }
}

TEST(KraynikReinelt, ReducedCellsStayWideSpanTheDeformedLatticeAndKeepTheirVolume) {
  struct Case {
    Boundaries b;
    FlowKind flow;
    double widest_loss;  // thinnest width / cube side never below this
  };
  for (const Case& c : {Case{Boundaries::kraynik_reinelt, FlowKind::planar, 0.85},
                        Case{Boundaries::generalised_kraynik_reinelt, FlowKind::planar, 0.75},
                        Case{Boundaries::generalised_kraynik_reinelt, FlowKind::uniaxial, 0.75},
                        Case{Boundaries::generalised_kraynik_reinelt, FlowKind::biaxial, 0.75}}) {
    const Mat3 g = flow_gradient(c.flow);
    const Mat3 h0 = 10.0 * *required_cell_shape(c.b, g);
    const auto d = make_deformation(c.b, Box(h0), g);
    int remaps = 0;
    CellEpoch last = d->epoch_at(0.0);
    double thinnest = 1e300;
    for (int k = 0; k <= 4000; ++k) {
      const double s = 20.0 * k / 4000;
      const CellState cell = d->cell_at(s);
      thinnest = std::min(thinnest, smallest_plane_width(cell.box.lattice()));
      EXPECT_NEAR(cell.box.volume(), 1000.0, 1e-9) << s;
      if (!(cell.epoch == last)) ++remaps;
      last = cell.epoch;
      // Same lattice as exp(G s) H0, checked where that basis is still accurate.
      if (s <= 6.0) {
        EXPECT_LT(distance_from_unimodular(cell.box.lattice(), unreduced_lattice(h0, g, s)),
                  1e-12 * std::exp(3.0 * s))
            << boundaries_name(c.b) << ' ' << flow_name(c.flow) << " strain " << s;
      }
    }
    EXPECT_GT(thinnest, c.widest_loss * 10.0) << boundaries_name(c.b) << ' ' << flow_name(c.flow);
    EXPECT_GE(remaps, 20) << boundaries_name(c.b) << ' ' << flow_name(c.flow);
  }
  // Where the log strain is a sum of whole units the reduced cell is the starting one:
  // a general diagonal flow along l1 + l2 for uniaxial-like stretching.
  const KraynikReineltLattice l = generalised_kraynik_reinelt();
  Mat3 g;
  for (int a = 0; a < 3; ++a) g(a, a) = l.units[0][a] + l.units[1][a];
  const KraynikReineltDeformation d(Box(10.0 * l.shape), g, l.units);
  const Mat3 start = d.box_at(0.25).lattice();
  for (int n = 1; n <= 8; ++n) {
    const Mat3 h = d.box_at(double(n) + 0.25).lattice();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(h(i, j), start(i, j), 1e-10) << n;
  }
}

TEST(KraynikReinelt, RefusesFlowsAndCellsItCannotRemap) {
  EXPECT_THROW(kraynik_reinelt_lattice(KraynikReineltFamily::planar, flow_gradient(FlowKind::uniaxial)),
               std::invalid_argument);
  EXPECT_THROW(kraynik_reinelt_lattice(KraynikReineltFamily::generalised, flow_gradient(FlowKind::shear)),
               std::invalid_argument);
  const KraynikReineltLattice l = generalised_kraynik_reinelt();
  // An orthogonal cube is not one of its lattices.
  EXPECT_THROW(KraynikReineltDeformation(Box::triclinic(10, 10, 10), flow_gradient(FlowKind::uniaxial), l.units),
               std::invalid_argument);
  // The planar unit cannot carry uniaxial stretching.
  const KraynikReineltLattice p = planar_kraynik_reinelt(1, 0);
  EXPECT_THROW(KraynikReineltDeformation(Box(10.0 * p.shape), flow_gradient(FlowKind::uniaxial), p.units),
               std::invalid_argument);
  // A cell reached by the deformation (any strain) is accepted as a new start.
  const KraynikReineltDeformation d(Box(10.0 * l.shape), flow_gradient(FlowKind::uniaxial), l.units);
  EXPECT_NO_THROW(KraynikReineltDeformation(d.box_at(7.3), flow_gradient(FlowKind::biaxial), l.units));
}

namespace {

// Every pair closer than a_i + a_j + cutoff, found in the unreduced basis
// H = exp(G s) H0 (lattice translations bounded through H^-1, however skewed H is),
// as (i, j, separation rounded to 1e-9) so that the bases need not agree.
std::set<std::tuple<int, int, long, long, long>> pairs_in_unreduced_frame(
    const Mat3& h, const std::vector<Vec3>& x, const std::vector<double>& radius, double cutoff) {
  std::set<std::tuple<int, int, long, long, long>> out;
  const Mat3 hi = inverse(h);
  const double reach = 2.0 * *std::max_element(radius.begin(), radius.end()) + cutoff;
  int bound[3];
  for (int k = 0; k < 3; ++k)
    bound[k] = int(std::ceil(reach * std::sqrt(hi(k, 0) * hi(k, 0) + hi(k, 1) * hi(k, 1) + hi(k, 2) * hi(k, 2)))) + 1;
  const int n = int(x.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const Vec3 s = hi * (x[i] - x[j]);
      const long c0 = std::lround(s.x), c1 = std::lround(s.y), c2 = std::lround(s.z);
      for (long a = c0 - bound[0]; a <= c0 + bound[0]; ++a)
        for (long b = c1 - bound[1]; b <= c1 + bound[1]; ++b)
          for (long c = c2 - bound[2]; c <= c2 + bound[2]; ++c) {
            const Vec3 r = x[i] - x[j] - h * Vec3{double(a), double(b), double(c)};
            const double rc = radius[i] + radius[j] + cutoff;
            if (norm2(r) < rc * rc)
              out.insert({i, j, std::lround(r.x * 1e9), std::lround(r.y * 1e9), std::lround(r.z * 1e9)});
          }
    }
  return out;
}

}  // namespace

TEST(KraynikReinelt, NeighbourListInReducedCellsMatchesBruteForceInTheUnreducedFrame) {
  std::mt19937_64 rng(11);
  for (Boundaries bc : {Boundaries::kraynik_reinelt, Boundaries::generalised_kraynik_reinelt}) {
    const FlowKind flow = bc == Boundaries::kraynik_reinelt ? FlowKind::planar : FlowKind::uniaxial;
    const Mat3 g = flow_gradient(flow);
    const Mat3 h0 = 9.0 * *required_cell_shape(bc, g);
    const auto d = make_deformation(bc, Box(h0), g);
    int checked = 0;
    for (double s : {0.0, 0.31, 0.77, 1.2, 2.05, 3.6, 4.9}) {
      const Box b = d->box_at(s);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      Particles p;
      for (int i = 0; i < 220; ++i)
        p.add(b.to_cartesian({u(rng), u(rng), u(rng)}), i % 2 ? 0.7 : 0.5, 1 + i % 2, 1.0);
      NeighbourList nl(0.05, 0.1);
      nl.build(b, p.position, p.radius);
      const PairList& pl = nl.pairs();
      std::set<std::tuple<int, int, long, long, long>> listed;
      for (int i = 0; i < int(p.size()); ++i)
        for (int q = pl.first[i]; q < pl.first[i + 1]; ++q) {
          const Vec3 r = listed_pair_geometry(b, p, pl, i, q).r;
          const auto key = std::make_tuple(i, pl.partner[q], std::lround(r.x * 1e9), std::lround(r.y * 1e9),
                                           std::lround(r.z * 1e9));
          EXPECT_TRUE(listed.insert(key).second) << "pair listed twice";
        }
      const auto reference = pairs_in_unreduced_frame(unreduced_lattice(h0, g, s), p.position, p.radius, 0.15);
      EXPECT_EQ(listed, reference) << boundaries_name(bc) << " strain " << s;
      checked += int(reference.size());
    }
    EXPECT_GT(checked, 1000);
  }
}

namespace {

SimulationSettings unbounded_settings(FlowKind k, Boundaries b, double rate, double dt) {
  SimulationSettings s = fixtures::model_settings(k, rate, dt);
  s.boundaries = b;
  return s;
}


}  // namespace

TEST(KraynikReinelt, WithoutPairForcesParticlesFollowTheAffineFlowThroughManyRemaps) {
  struct Case {
    FlowKind flow;
    Boundaries b;
    double strain;
  };
  for (const Case& c : {Case{FlowKind::planar, Boundaries::kraynik_reinelt, 10.0},
                        Case{FlowKind::planar, Boundaries::generalised_kraynik_reinelt, 6.0},
                        Case{FlowKind::uniaxial, Boundaries::generalised_kraynik_reinelt, 8.0},
                        Case{FlowKind::biaxial, Boundaries::generalised_kraynik_reinelt, 4.0}}) {
    const Mat3 g = flow_gradient(c.flow);
    const auto init = fixtures::packing_in(*required_cell_shape(c.b, g), 300, 0.2, 7);
    SimulationSettings s = unbounded_settings(c.flow, c.b, 0.2, 0.01);
    s.interactions.lubrication = false;
    s.interactions.contacts = false;
    Simulation sim(s, init.particles, init.box);
    int remaps = 0;
    CellEpoch last = sim.deformation().epoch_at(0.0);
    while (sim.strain() < c.strain - 1e-9) {
      sim.step();
      const CellEpoch e = sim.deformation().epoch_at(sim.strain());
      if (!(e == last)) ++remaps;
      last = e;
    }
    EXPECT_GE(remaps, 10) << flow_name(c.flow);
    // exp(G s) x0 and the particle differ by a lattice vector of the current cell.
    const Mat3 d = matrix_exponential(sim.strain() * s.gradient);
    const Particles now = in_id_order(sim.particles());
    double worst_x = 0.0, worst_v = 0.0, speed = 0.0;
    for (std::size_t i = 0; i < now.size(); ++i) {
      const Vec3 expected = d * init.particles.position[i];
      worst_x = std::max(worst_x, norm(sim.box().minimum_image(now.position[i], expected)));
      const Vec3 u = sim.flow().velocity(now.position[i]);
      worst_v = std::max(worst_v, norm(now.velocity[i] - u));
      speed = std::max(speed, norm(u));
    }
    // Positions grow as exp(G s) x0: rounding relative to the stretched coordinate.
    const double scale = std::cbrt(init.box.volume()) * std::exp(2.0 * c.strain);
    EXPECT_LT(worst_x, 1e-12 * scale) << flow_name(c.flow);
    EXPECT_LT(worst_v, 1e-12 * speed) << flow_name(c.flow);
    // Einstein stress: eta = Tr_N (1 + 5/2 phi) with Tr_N = 4, 3, 6.
    const Sample ms = sim.measure();
    EXPECT_NEAR(ms.flow.viscosity / (1.0 + 2.5 * 0.2) / newtonian_trouton(c.flow), 1.0, 1e-6) << flow_name(c.flow);
  }
}

TEST(KraynikReinelt, RemappingCellFollowsTheSameTrajectoryAsADeformingCellOfTheSameLattice) {
  // Interacting particles (lubrication, frictional contacts) from one rotated start:
  // the Kraynik-Reinelt run remaps and re-reduces its basis; the deforming run keeps the
  // exponentially stretched basis. Physically the runs are identical, so positions,
  // velocities and contact springs must agree to rounding: nothing is lost or doubled at
  // a remap, and each contact's history is carried through. Rounding differences (other
  // bases, other pair orders) grow chaotically in a suspension, so the comparison is
  // kept dilute and short: ~1e-10 is reached by strain 0.5 at phi = 0.3 (1e-6 at 0.38);
  // a missed or doubled pair or a dropped spring differs by 1e-3 or more.
  for (FlowKind flow : {FlowKind::planar, FlowKind::uniaxial}) {
    const Boundaries b = flow == FlowKind::planar ? Boundaries::kraynik_reinelt : Boundaries::generalised_kraynik_reinelt;
    const Mat3 g = flow_gradient(flow);
    const auto init = fixtures::packing_in(*required_cell_shape(b, g), 600, 0.3, 3);
    const SimulationSettings remapping = unbounded_settings(flow, b, 0.5, 2e-3);
    SimulationSettings deforming = remapping;
    deforming.boundaries = Boundaries::deforming;
    Simulation kr(remapping, init.particles, init.box);
    Simulation plain(deforming, init.particles, init.box);
    const int remaps = fixtures::step_side_by_side(kr, plain, 0.5);
    EXPECT_GE(remaps, 2) << flow_name(flow);
    const fixtures::RunDifference d = fixtures::run_difference(kr, plain);
    const double dx = d.dx;
    EXPECT_LT(d.dx, 1e-8) << flow_name(flow);
    EXPECT_LT(d.dv, 1e-6 * d.vmax) << flow_name(flow);
    // The same contacts with the same springs.
    auto by_ids = [](const Simulation& s) {
      std::map<std::pair<int, int>, Vec3> m;
      for (const StoredContact& k : stored_contacts(s.neighbours().pairs(), s.history(), s.particles().id))
        if (k.touching) m[{k.i, k.j}] = k.spring;
      return m;
    };
    const auto ka = by_ids(kr), kc = by_ids(plain);
    EXPECT_GT(ka.size(), 20u) << flow_name(flow);
    ASSERT_EQ(ka.size(), kc.size()) << flow_name(flow);
    double ds = 0.0, smax = 0.0;
    for (const auto& [ids, u] : ka) {
      ASSERT_TRUE(kc.count(ids)) << flow_name(flow);
      ds = std::max(ds, norm(u - kc.at(ids)));
      smax = std::max(smax, norm(u));
    }
    EXPECT_GT(smax, 0.0);
    EXPECT_LT(ds, 1e-6 * smax) << flow_name(flow);
    // Same stress.
    const Sample ma = kr.measure(), mc = plain.measure();
    EXPECT_NEAR(ma.flow.viscosity, mc.flow.viscosity, 1e-6 * std::abs(mc.flow.viscosity)) << flow_name(flow);
    std::printf("%s: %d remaps, %zu contacts, dx %.2g, spring difference %.2g of %.2g\n", flow_name(flow), remaps, ka.size(), dx, ds, smax);
  }
}

TEST(KraynikReinelt, ContinuationFromASnapshotIsBitIdenticalAcrossRemaps) {
  const Boundaries b = Boundaries::generalised_kraynik_reinelt;
  const Mat3 g = flow_gradient(FlowKind::biaxial);
  const auto init = fixtures::packing_in(*required_cell_shape(b, g), 300, 0.4, 9);
  const SimulationSettings s = unbounded_settings(FlowKind::biaxial, b, 0.5, 2e-3);
  Simulation a(s, init.particles, init.box);
  for (int k = 0; k < 150; ++k) a.step();
  Simulation restarted(s, a.snapshot());
  int remaps = 0;
  for (int k = 0; k < 250; ++k) {
    const CellEpoch before = a.deformation().epoch_at(a.strain());
    a.step();
    restarted.step();
    if (!(a.deformation().epoch_at(a.strain()) == before)) ++remaps;
  }
  EXPECT_GE(remaps, 1);
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    EXPECT_EQ(a.particles().position[i], restarted.particles().position[i]);
    EXPECT_EQ(a.particles().velocity[i], restarted.particles().velocity[i]);
  }
}
