// The inertialess integrator's linear system: each pair block against finite differences
// of the explicit lubrication law, its symmetry and rigid-body null space, the assembled
// matrix against the explicit pair loop (drag + lubrication) at arbitrary velocities, a
// two-sphere solve against the closed-form inversion, and CHOLMOD against PCG.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "core/constants.hpp"
#include "forces/interactions.hpp"
#include "forces/lubrication_coefficients.hpp"
#include "neighbours/pair_list.hpp"
#include "overdamped/resistance_matrix.hpp"
#include "overdamped/sparse_solver.hpp"
#include "test_support.hpp"

using namespace rheodem;

namespace {
using Vec12 = Eigen::Matrix<double, 12, 1>;

// [F1, G1, F2, G2] of the explicit law for velocities v = [U1, W1, U2, W2].
Vec12 explicit_pair(const Vec3& n, double gap, double a1, double a2, const Vec12& v, const LubricationParams& p) {
  PairKinematics k;
  k.r = (a1 + a2 + gap) * n;
  k.a1 = a1;
  k.a2 = a2;
  k.U1 = {v(0), v(1), v(2)};
  k.W1 = {v(3), v(4), v(5)};
  k.U2 = {v(6), v(7), v(8)};
  k.W2 = {v(9), v(10), v(11)};
  const PairForce f = lubrication_force(k, n, gap, lubrication_coefficients(a1, a2), p);
  return fixtures::stacked(f);
}

const LubricationParams kLub{0.1, 0.025, 0.0005};
}  // namespace

TEST(ResistanceMatrix, PairBlockIsMinusTheDerivativeOfTheLubricationLawAndSymmetric) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 0.024);  // inside the cutoff 0.025
  for (int trial = 0; trial < 40; ++trial) {
    Vec3 n{g(rng), g(rng), g(rng)};
    n = n / norm(n);
    const double a1 = trial % 2 ? 0.7 : 0.5, a2 = trial % 3 ? 0.5 : 0.7;
    const double gap = trial == 0 ? 0.0002 : u(rng);  // one below h_min (regularised)
    const auto b = pair_resistance(n, gap, lubrication_coefficients(a1, a2), kLub);
    EXPECT_LT((b - b.transpose()).norm(), 1e-12 * b.norm());
    Vec12 v;
    for (int k = 0; k < 12; ++k) v(k) = g(rng);
    // Central differences of the explicit law, column by column.
    const double eps = 1e-4;
    for (int k = 0; k < 12; ++k) {
      Vec12 dv = Vec12::Zero();
      dv(k) = eps;
      const Vec12 fd = (explicit_pair(n, gap, a1, a2, v + dv, kLub) - explicit_pair(n, gap, a1, a2, v - dv, kLub)) /
                       (2.0 * eps);
      EXPECT_LT((fd + b.col(k)).norm(), 1e-7 * (1.0 + b.col(k).norm())) << "trial " << trial << " column " << k;
    }
    // Positive semi-definite; rigid translation exerts nothing. Rigid rotation about any
    // point, U_i = Omega x (x_i - c), W_i = Omega, leaves only the force
    // F1 = -eta YA h (Omega x n): the model's |YB11| + |YB21| is YA (a1 + a2), the
    // centre distance less the gap h (lubrication.hpp), so the force vanishes at contact.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> eig(b);
    EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-10 * eig.eigenvalues().maxCoeff());
    Vec12 translation;
    translation << 1, 2, 3, 0, 0, 0, 1, 2, 3, 0, 0, 0;
    EXPECT_LT((b * translation).norm(), 1e-12 * b.norm() * translation.norm());
    const Vec3 omega{g(rng), g(rng), g(rng)}, centre{g(rng), g(rng), g(rng)};
    const Vec3 r = (a1 + a2 + gap) * n;
    const Vec3 U1 = cross(omega, r - centre), U2 = cross(omega, -centre);
    Vec12 rigid;
    rigid << U1.x, U1.y, U1.z, omega.x, omega.y, omega.z, U2.x, U2.y, U2.z, omega.x, omega.y, omega.z;
    const Vec12 f = -(b * rigid);  // [F1, G1, F2, G2]
    const LubricationScalars sc = lubrication_scalars(gap, lubrication_coefficients(a1, a2), kLub);
    EXPECT_NEAR(sc.yb11 + sc.yb21, sc.ya * (a1 + a2), 1e-12 * sc.ya);
    const Vec3 expected = -kLub.eta_f * sc.ya * gap * cross(omega, n);
    for (int x = 0; x < 3; ++x) {
      EXPECT_NEAR(f(x), expected[x], 1e-9 * b.norm() * rigid.norm()) << "trial " << trial;
      EXPECT_NEAR(f(6 + x), -expected[x], 1e-9 * b.norm() * rigid.norm()) << "trial " << trial;
    }
  }
  // Beyond the cutoff: nothing.
  EXPECT_EQ(pair_resistance({1, 0, 0}, 0.03, lubrication_coefficients(0.5, 0.5), kLub).norm(), 0.0);
}

TEST(ResistanceMatrix, AssembledSystemReproducesTheExplicitPairLoopAtAnyVelocities) {
  // F_h(V) = -R (V - V_inf) + F_E, with F_h the explicit drag + lubrication of the pair
  // loop, in a sheared (tilted, periodic) cell where pairs cross the faces.
  const auto init = fixtures::packing(120, 0.5, 3);
  SimulationSettings s = fixtures::model_settings(FlowKind::shear, 0.3, 1e-3);
  s.interactions.contacts = false;
  Particles p = init.particles;
  Mat3 h = init.box.lattice();
  h(0, 1) = 0.3 * h(1, 1);
  const Box box(h);
  ImposedFlow flow = ImposedFlow::simple_shear(0.3);
  NeighbourList nl(s.interactions.lub.h_cut, 0.1);
  nl.build(box, p.position, p.radius);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 0.05);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] = flow.velocity(p.position[i]) + Vec3{g(rng), g(rng), g(rng)};
    p.angular_velocity[i] = flow.angular_velocity + Vec3{g(rng), g(rng), g(rng)};
  }
  ContactHistory history;
  history.resize(nl.pairs().size());
  PairBuffers buffers;
  buffers.resize(nl.pairs().size());
  compute_forces(box, flow, nl.pairs(), s.interactions, 0.0, p, history, buffers);
  const ResistanceSystem sys = assemble_resistance(box, flow, p, nl.pairs(), true, s.interactions.lub);
  const int n = int(p.size());
  Eigen::VectorXd rel(6 * n);
  for (int i = 0; i < n; ++i) {
    const Vec3 du = p.velocity[i] - flow.velocity(p.position[i]);
    const Vec3 dw = p.angular_velocity[i] - flow.angular_velocity;
    for (int x = 0; x < 3; ++x) {
      rel(6 * i + x) = du[x];
      rel(6 * i + 3 + x) = dw[x];
    }
  }
  Eigen::VectorXd r_rel;
  sys.R.multiply(rel, r_rel);
  const Eigen::VectorXd predicted = -r_rel + sys.rhs_E;
  double worst = 0.0, scale = 0.0;
  int lubricated = 0;
  for (int i = 0; i < n; ++i)
    for (int x = 0; x < 3; ++x) {
      worst = std::max({worst, std::abs(predicted(6 * i + x) - p.force[i][x]),
                        std::abs(predicted(6 * i + 3 + x) - p.torque[i][x])});
      scale = std::max(scale, std::abs(p.force[i][x]));
    }
  for (int q = 0; q < nl.pairs().size(); ++q) lubricated += buffers.pair[q].force != Vec3{};
  EXPECT_GT(lubricated, 50);
  EXPECT_LT(worst, 1e-10 * scale);
}

TEST(ResistanceMatrix, TwoSpheresPushedTogetherMoveAsTheClosedFormInversion) {
  // Equal spheres along x at gap h, forces +F and -F along the line of centres, no flow:
  // (6 pi eta a + eta XA) U1 - eta XA U2 = F and the mirror equation give
  // U1 = -U2 = F / (6 pi eta a + 2 eta XA), with no rotation.
  const double a = 0.5, h = 0.004, eta = kLub.eta_f, F = 0.7;
  Particles p;
  p.add({0.5 * (2 * a + h), 0, 0}, a, 1, 1.0);
  p.add({-0.5 * (2 * a + h), 0, 0}, a, 1, 1.0);
  const Box box = Box::triclinic(20, 20, 20);
  NeighbourList nl(kLub.h_cut, 0.1);
  nl.build(box, p.position, p.radius);
  const ResistanceSystem sys = assemble_resistance(box, ImposedFlow::simple_shear(0.0), p, nl.pairs(), true, kLub);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(12);
  b(0) = -F;  // particle 0 sits at +x: pushed towards -x, particle 1 towards +x
  b(6) = F;
  const LubricationScalars r = lubrication_scalars(h, lubrication_coefficients(a, a), kLub);
  const double expected = F / (6.0 * kPi * eta * a + 2.0 * eta * r.xa);
  for (SolverKind kind : {SolverKind::cholmod, SolverKind::pcg}) {
    ResistanceSolver solver(kind, 1e-12);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(12);
    const SolveReport rep = solver.solve(sys.R, b, x);
    ASSERT_TRUE(rep.ok);
    EXPECT_NEAR(x(0), -expected, 1e-10 * expected);
    EXPECT_NEAR(x(6), expected, 1e-10 * expected);
    for (int k : {1, 2, 3, 4, 5, 7, 8, 9, 10, 11}) EXPECT_NEAR(x(k), 0.0, 1e-12 * expected);
  }
  // A tangential push couples translation and rotation: against a dense solve of the
  // full 12x12 system (an independent factorisation).
  b.setZero();
  b(1) = F;
  b(7) = -F;
  const Eigen::MatrixXd dense = Eigen::MatrixXd(symmetric_from_lower(lower_triangle(sys.R)));
  const Eigen::VectorXd ref = dense.ldlt().solve(b);
  ResistanceSolver solver(SolverKind::cholmod);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(12);
  ASSERT_TRUE(solver.solve(sys.R, b, x).ok);
  EXPECT_LT((x - ref).norm(), 1e-12 * ref.norm());
  EXPECT_GT(std::abs(x(5)), 1e-3 * std::abs(x(1)));  // the lubricated pair rolls
}

TEST(ResistanceMatrix, CholmodAndPcgAgreeAndTheAnalysisIsReusedWhileThePatternHolds) {
  const auto init = fixtures::packing(400, 0.55, 6);
  NeighbourList nl(kLub.h_cut, 0.1);
  nl.build(init.box, init.particles.position, init.particles.radius);
  const ImposedFlow flow = ImposedFlow::simple_shear(0.2);
  const ResistanceSystem sys = assemble_resistance(init.box, flow, init.particles, nl.pairs(), true, kLub);
  ResistanceSolver chol(SolverKind::cholmod), pcg(SolverKind::pcg, 1e-12);
  Eigen::VectorXd x1 = Eigen::VectorXd::Zero(sys.rhs_E.size()), x2 = x1;
  const SolveReport r1 = chol.solve(sys.R, sys.rhs_E, x1);
  const SolveReport r2 = pcg.solve(sys.R, sys.rhs_E, x2);
  ASSERT_TRUE(r1.ok);
  ASSERT_TRUE(r2.ok);
  EXPECT_TRUE(r1.analysed);
  EXPECT_LT(r1.residual, 1e-12);
  EXPECT_LT(r2.residual, 1e-11);
  EXPECT_GT(r2.iterations, 1);
  EXPECT_LT((x1 - x2).norm(), 1e-9 * x1.norm());
  // Same pattern, new values (the cell moved a little): factorised without a new analysis.
  BlockMatrix scaled = sys.R;
  for (Block6& d : scaled.diagonal) d *= 1.5;
  for (Block6& o : scaled.off) o *= 1.5;
  Eigen::VectorXd x3 = x1;
  const SolveReport r3 = chol.solve(scaled, sys.rhs_E, x3);
  EXPECT_FALSE(r3.analysed);
  EXPECT_LT((1.5 * x3 - x1).norm(), 1e-10 * x1.norm());
}

TEST(ResistanceMatrix, SlidingContactStiffnessIsMinusTheDerivativeOfTheEndOfStepContactLaw) {
  // A contact at the Coulomb limit over a step h: the spring grows with the slip at the
  // start, the pair moves by h (U1 - U2), and the law caps the spring at the end's overlap.
  // For velocity changes with no normal relative motion (the coupling to the overlap, kept
  // apart by the exact step, vanishes there) the force and torques change by minus the
  // matrix add_contact_stiffness builds: h k_t rho across the force's direction (its turn),
  // none along it. Central differences; the matrix drops the turning of the forces with
  // the normal, relative size (k_n delta / r) / (k_t rho) = 2e-5 at this overlap (and 1e-8
  // at the paper's loads), so 1e-3 is a bound a wrong factor of the turn (50 %) fails.
  const ContactParams cp{50000.0, 50000.0 * 2 / 7.0, 1.0};
  const double a1 = 0.7, a2 = 0.5, delta = 1e-5, h = 1e-3;
  const Vec3 n = Vec3{1.0, 2.0, 2.0} / 3.0;
  const Vec3 t0 = Vec3{2.0, -1.0, 0.0} / std::sqrt(5.0);  // tangential, n . t0 = 0
  const Vec3 spring0 = (0.995 * cp.mu * cp.k_n * delta / cp.k_t) * t0;
  Eigen::Matrix<double, 12, 1> V0;
  V0 << 0.2, -0.1, 0.05, 0.3, 0.1, -0.2, -0.1, 0.3, 0.0, -0.1, 0.2, 0.1;
  V0 *= 0.01;
  for (int x = 0; x < 3; ++x) V0(x) += 0.02 * t0[x];  // a slip along the spring: it slides
  {
    const Vec3 rel = Vec3{V0(0), V0(1), V0(2)} - Vec3{V0(6), V0(7), V0(8)};  // and keeps its overlap
    for (int x = 0; x < 3; ++x) V0(x) -= dot(rel, n) * n[x];
  }
  const Vec3 r0 = (a1 + a2 - delta) * n;
  auto part = [](const Eigen::Matrix<double, 12, 1>& V, int k) { return Vec3{V(k), V(k + 1), V(k + 2)}; };
  // The grown spring and the end's force and torques (rows F1, G1, F2, G2) at velocities V.
  auto law = [&](const Eigen::Matrix<double, 12, 1>& V, Vec3& grown, Vec3& r_end) {
    const Vec3 slip = contact_slip(part(V, 0), part(V, 6), part(V, 3), part(V, 9), a1, a2, n);
    grown = project_spring(spring0, n) + h * (slip - dot(slip, n) * n);
    r_end = r0 + h * (part(V, 0) - part(V, 6));
    PairKinematics k;
    k.r = r_end;
    k.a1 = a1;
    k.a2 = a2;
    const ContactResult c = contact_force(k, grown, 0.0, cp);
    return fixtures::stacked(c.force);
  };
  Vec3 grown, r_end;
  law(V0, grown, r_end);
  // The matrix at the step's end for the base velocities.
  Particles p;
  p.add(0.5 * r_end, a1, 0, 1.0);
  p.add(-0.5 * r_end, a2, 1, 1.0);
  const Box box = Box::triclinic(20, 20, 20);
  NeighbourList nl(0.05, 0.1);
  nl.build(box, p.position, p.radius);
  ASSERT_EQ(nl.pairs().size(), 1);
  ContactHistory capped, uncapped;
  capped.resize(1);
  uncapped.resize(1);
  uncapped.spring[0] = grown;
  uncapped.touching[0] = 1;
  PairKinematics k;
  k.r = r_end;
  k.a1 = a1;
  k.a2 = a2;
  const ContactResult end = contact_force(k, grown, 0.0, cp);
  ASSERT_TRUE(end.sliding);
  capped.spring[0] = end.spring;
  BlockMatrix m;
  m.n = 2;
  m.diagonal.assign(2, Block6::Zero());
  pair_blocks(nl.pairs(), 2, m);
  add_contact_stiffness(m, nullptr, nullptr, box, p, nl.pairs(), capped, h, cp, &uncapped);
  const Eigen::MatrixXd K = Eigen::MatrixXd(symmetric_from_lower(lower_triangle(m)));
  const Vec3 ne = r_end / norm(r_end);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::Matrix<double, 12, 1> v;
    for (int q = 0; q < 12; ++q) v(q) = g(rng);
    const Vec3 rel = part(v, 0) - part(v, 6);  // remove the normal relative motion
    for (int x = 0; x < 3; ++x) v(x) -= 0.5 * dot(rel, ne) * ne[x], v(6 + x) += 0.5 * dot(rel, ne) * ne[x];
    const double eps = 1e-5;
    Vec3 gs, rs;
    const Eigen::Matrix<double, 12, 1> fd = -(law(V0 + eps * v, gs, rs) - law(V0 - eps * v, gs, rs)) / (2 * eps);
    const Eigen::VectorXd Kv = K * Eigen::VectorXd(v);
    EXPECT_LT((fd - Kv).norm(), 1e-3 * fd.norm()) << "trial " << trial << "\nfd " << fd.transpose()
                                                   << "\nKv " << Kv.transpose();
  }
}
