// The block form of the resistance matrix and its incomplete block Cholesky factor: the
// block product against the dense symmetric matrix, the defining property of IC(0)
// (L L^T = A on A's block pattern, dropped fill only off it) on a dense packing with
// implicit contact springs, exactness on a chain of pairs, and the diagonal shift that
// rescues a breakdown.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "neighbours/pair_list.hpp"
#include "overdamped/block_incomplete_cholesky.hpp"
#include "overdamped/block_matrix.hpp"
#include "overdamped/resistance_matrix.hpp"
#include "overdamped/sparse_solver.hpp"
#include "test_support.hpp"

using namespace rheodem;

namespace {
const LubricationParams kLub{0.1, 0.025, 0.0005};

Eigen::MatrixXd dense(const BlockMatrix& a) { return symmetric_from_lower(lower_triangle(a)); }

// A dense packing whose particles are swollen by 1 % so that many pairs overlap, with
// lubrication and contact springs taken implicitly over dt = 1e-3 (k_n dt / (6 pi eta_f a)
// ~ 50: the stiff couplings the preconditioner has to handle).
ResistanceSystem swollen_packing_system(int n) {
  auto init = fixtures::packing(n, 0.55, 3);
  for (double& r : init.particles.radius) r *= 1.01;
  NeighbourList nl(kLub.h_cut, 0.05);
  nl.build(init.box, init.particles.position, init.particles.radius);
  ImplicitContacts ic;
  ic.dt = 1e-3;
  ic.params = ContactParams{50000.0, 50000.0 * 2.0 / 7.0, 1.0};
  return assemble_resistance(init.box, ImposedFlow::simple_shear(0.02), init.particles, nl.pairs(), true, kLub, ic);
}

// Whether particles i and j share a block of a.
bool in_pattern(const BlockMatrix& a, int i, int j) {
  if (i == j) return true;
  for (int e = 0; e < a.blocks(); ++e)
    if ((a.row[std::size_t(e)] == i && a.col[std::size_t(e)] == j) ||
        (a.row[std::size_t(e)] == j && a.col[std::size_t(e)] == i))
      return true;
  return false;
}

// Three equal spheres on the x axis, neighbours 0.01 apart, the outer two far beyond the
// cutoff of each other; `middle` is the index of the one in the middle.
ResistanceSystem chain_system(int middle) {
  const double a = 0.5, step = 2 * a + 0.01;
  Particles p;
  const int outer[2] = {middle == 0 ? 1 : 0, middle == 2 ? 1 : 2};
  std::vector<double> x(3);
  x[std::size_t(outer[0])] = -step;
  x[std::size_t(middle)] = 0.0;
  x[std::size_t(outer[1])] = step;
  for (int i = 0; i < 3; ++i) p.add({x[std::size_t(i)], 0, 0}, a, 1, 1.0);
  const Box box = Box::triclinic(20, 20, 20);
  NeighbourList nl(kLub.h_cut, 0.05);
  nl.build(box, p.position, p.radius);
  return assemble_resistance(box, ImposedFlow::simple_shear(0.0), p, nl.pairs(), true, kLub);
}
}  // namespace

TEST(BlockMatrix, ProductEqualsTheDenseSymmetricMatrix) {
  const ResistanceSystem sys = swollen_packing_system(150);
  ASSERT_GT(sys.R.blocks(), 150);
  const Eigen::MatrixXd m = dense(sys.R);
  EXPECT_LT((m - m.transpose()).norm(), 1e-14 * m.norm());
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g;
  Eigen::VectorXd x(m.rows()), y;
  for (Eigen::Index k = 0; k < x.size(); ++k) x(k) = g(rng);
  sys.R.multiply(x, y);
  EXPECT_LT((y - m * x).norm(), 1e-13 * (m * x).norm());
}

TEST(BlockIncompleteCholesky, EqualsTheMatrixOnItsPatternAndDropsFillOnlyOffIt) {
  const ResistanceSystem sys = swollen_packing_system(150);
  BlockIncompleteCholesky ic;
  ASSERT_TRUE(ic.compute(sys.R));
  const Eigen::MatrixXd a = dense(sys.R);
  const Eigen::MatrixXd l = ic.dense_factor();
  const Eigen::MatrixXd llt = l * l.transpose();
  // A shifted factorisation matches A with its diagonal raised by the shift.
  Eigen::MatrixXd target = a;
  target.diagonal() *= 1.0 + ic.shift();
  const int n = sys.R.n;
  const double scale = a.cwiseAbs().maxCoeff();
  double on = 0.0, off = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double d = (llt.block<6, 6>(6 * i, 6 * j) - target.block<6, 6>(6 * i, 6 * j)).cwiseAbs().maxCoeff();
      if (in_pattern(sys.R, i, j)) on = std::max(on, d);
      else off = std::max(off, d);
    }
  EXPECT_LT(on, 1e-11 * scale);
  EXPECT_GT(off, 1e-6 * scale);  // fill was dropped: the factor is incomplete
  // L is block lower triangular with lower-triangular diagonal blocks.
  EXPECT_EQ(l.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().cwiseAbs().maxCoeff(), 0.0);
}

TEST(BlockIncompleteCholesky, AChainInItsOwnOrderIsFactorisedExactly) {
  // Eliminating an end of the chain creates no fill, so L L^T = A. With the middle sphere
  // first the fill between the two ends is dropped.
  const ResistanceSystem chain = chain_system(1);
  ASSERT_EQ(chain.R.blocks(), 2);
  BlockIncompleteCholesky ic;
  ASSERT_TRUE(ic.compute(chain.R));
  EXPECT_EQ(ic.shift(), 0.0);
  const Eigen::MatrixXd a = dense(chain.R);
  const Eigen::MatrixXd l = ic.dense_factor();
  EXPECT_LT((l * l.transpose() - a).norm(), 1e-13 * a.norm());
  Eigen::VectorXd b = Eigen::VectorXd::Zero(18), x;
  b(0) = 1.0;
  b(13) = -0.5;
  ic.solve(b, x);
  EXPECT_LT((a * x - b).norm(), 1e-12 * b.norm());

  const ResistanceSystem centre_first = chain_system(0);
  ASSERT_TRUE(ic.compute(centre_first.R));
  const Eigen::MatrixXd a0 = dense(centre_first.R);
  const Eigen::MatrixXd l0 = ic.dense_factor();
  Eigen::MatrixXd d0 = l0 * l0.transpose() - a0;
  const double ends = d0.block<6, 6>(6, 12).norm();  // the two ends, not a pair
  EXPECT_GT(ends, 1e-6 * a0.norm());
  d0.block<6, 6>(6, 12).setZero();
  d0.block<6, 6>(12, 6).setZero();
  EXPECT_LT(d0.norm(), 1e-13 * a0.norm());
}

TEST(BlockIncompleteCholesky, ABreakdownIsShiftedAwayAndTheSolveStaysExact) {
  // A positive-definite matrix (smallest eigenvalue 0.12) on the cycle 0-1-3-2-0 whose
  // IC(0) meets a negative pivot: eliminating 0 drops the fill between 1 and 2. With the
  // diagonal raised by 10 % (the first shift of the sequence that works, checked with an
  // independent scalar IC(0)) it factorises; the Krylov solve it preconditions (GMRES,
  // that of the frictional Newton systems, here with no nonsymmetric part) still solves
  // A x = b exactly.
  BlockMatrix a;
  a.n = 4;
  a.diagonal.assign(4, Block6::Identity());
  const int rows[4] = {1, 2, 3, 3}, cols[4] = {0, 0, 1, 2};
  const double values[4] = {-0.7, 0.45, -0.45, -0.75};
  for (int e = 0; e < 4; ++e) {
    a.row.push_back(rows[e]);
    a.col.push_back(cols[e]);
    a.off.push_back(values[e] * Block6::Identity());
  }
  const Eigen::MatrixXd m = dense(a);
  ASSERT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues().minCoeff(), 0.1);
  BlockIncompleteCholesky ic;
  ASSERT_TRUE(ic.compute(a));
  EXPECT_EQ(ic.shift(), 0.1);
  ResistanceSolver solver(SolverKind::pcg, 1e-12);
  Eigen::VectorXd b(24), x = Eigen::VectorXd::Zero(24);
  for (int k = 0; k < 24; ++k) b(k) = 1.0 + 0.1 * k;
  const NonsymmetricPart none = [](const Eigen::VectorXd&, Eigen::VectorXd&) {};
  const SolveReport r = solver.solve_to(a, none, b, x, 1e-12 * b.norm());
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.shift, 0.1);
  EXPECT_LT((x - m.ldlt().solve(b)).norm(), 1e-10 * x.norm());
}
