// The network preconditioner (overdamped/network_preconditioner.hpp): exact for a matrix
// that is a block diagonal plus stiff normal springs (the Woodbury identity, the normals
// and stiffnesses read off the blocks, the signs of C), and on a packing at the paper's
// stiffness a conjugate gradient that needs a small fraction of the incomplete factor's
// iterations, and the incomplete factor taking over where the remainder D is not
// positive definite.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "neighbours/pair_list.hpp"
#include "overdamped/block_incomplete_cholesky.hpp"
#include "overdamped/network_preconditioner.hpp"
#include "overdamped/resistance_matrix.hpp"
#include "overdamped/sparse_solver.hpp"
#include "test_support.hpp"

using namespace rheodem;

namespace {
Eigen::MatrixXd dense(const BlockMatrix& a) { return symmetric_from_lower(lower_triangle(a)); }

// Preconditioned conjugate gradient on a dense matrix, to |r| <= tol |b|; its iterations.
template <class Apply>
int pcg_iterations(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, const Apply& m, double tol) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size()), r = b, z;
  m(r, z);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  for (int it = 1; it <= 20000; ++it) {
    const Eigen::VectorXd q = a * p;
    const double alpha = rz / p.dot(q);
    x += alpha * p;
    r -= alpha * q;
    if (r.norm() <= tol * b.norm()) return it;
    m(r, z);
    const double next = r.dot(z);
    p = z + (next / rz) * p;
    rz = next;
  }
  return -1;
}

// 150 particles at phi = 0.55 swollen by 1 % so that ~200 pairs overlap, with lubrication
// and implicit contact springs over a step dt, in shear at rate 1e-3; `touching` (optional)
// counts the overlapping pairs.
ResistanceSystem swollen_packing_system(double dt, const ContactParams& contacts, int* touching = nullptr) {
  auto init = fixtures::packing(150, 0.55, 3);
  for (double& r : init.particles.radius) r *= 1.01;
  const LubricationParams lub{0.1, 0.025, 0.0005};
  NeighbourList nl(lub.h_cut, 0.05);
  nl.build(init.box, init.particles.position, init.particles.radius);
  ImplicitContacts ic;
  ic.dt = dt;
  ic.params = contacts;
  if (touching) {
    *touching = 0;
    for_each_listed_pair(init.box, init.particles, nl.pairs(), [&](const PairGeometry& e) { *touching += e.touching(); });
  }
  return assemble_resistance(init.box, ImposedFlow::simple_shear(1e-3), init.particles, nl.pairs(), true, lub, ic);
}

// Conjugate-gradient iterations on sys.R with the incomplete factor and with the network
// preconditioner (in that order), to a relative residual of 1e-10 on one right-hand side.
std::pair<int, int> iterations_incomplete_and_network(const ResistanceSystem& sys, NetworkPreconditioner& network) {
  const Eigen::MatrixXd m = dense(sys.R);
  Eigen::VectorXd rhs(m.rows());
  for (Eigen::Index k = 0; k < rhs.size(); ++k) rhs(k) = std::cos(0.3 * double(k));
  BlockIncompleteCholesky incomplete;
  EXPECT_TRUE(incomplete.compute(sys.R));
  EXPECT_TRUE(network.compute(sys.R));
  return {pcg_iterations(m, rhs, [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { incomplete.solve(r, z); }, 1e-10),
          pcg_iterations(m, rhs, [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { network.solve(r, z); }, 1e-10)};
}
}  // namespace

TEST(NetworkPreconditioner, IsTheExactInverseOfDragAndStiffNormalSprings) {
  // Six particles, each with its own positive-definite 6x6 block (translation-rotation
  // coupled, unlike scales), joined by seven springs of stiffness 1e5 along random
  // normals: A = D + sum_p K_p c_p c_p^T, c_p = (n_p on i, -n_p on j). The preconditioner
  // must invert it exactly (it reads K_p and n_p off the off-diagonal blocks and D off
  // the diagonal), and a wrong sign of C or a missing row leaves B A far from I.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  BlockMatrix a;
  a.n = 6;
  for (int i = 0; i < a.n; ++i) {
    Block6 m;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) m(r, c) = g(rng);
    Vector6 scale;
    scale << 1.0, 1.0, 1.0, 0.3, 0.3, 0.3;  // rotations on another scale
    a.diagonal.push_back(scale.asDiagonal() * (m * m.transpose() + Block6::Identity()) * scale.asDiagonal());
  }
  const int pi[7] = {1, 2, 3, 4, 5, 3, 5}, pj[7] = {0, 1, 2, 3, 4, 0, 1};
  for (int p = 0; p < 7; ++p) {
    Eigen::Vector3d n(g(rng), g(rng), g(rng));
    n.normalize();
    const double k = 1e5 * (1.0 + p);
    const Eigen::Matrix3d knn = k * n * n.transpose();
    a.diagonal[std::size_t(pi[p])].topLeftCorner<3, 3>() += knn;
    a.diagonal[std::size_t(pj[p])].topLeftCorner<3, 3>() += knn;
    Block6 off = Block6::Zero();
    off.topLeftCorner<3, 3>() = -knn;
    a.row.push_back(pi[p]);
    a.col.push_back(pj[p]);
    a.off.push_back(off);
  }
  NetworkPreconditioner b;
  ASSERT_TRUE(b.compute(a));
  EXPECT_EQ(b.rows(), 7);
  const Eigen::MatrixXd m = dense(a);
  const Eigen::MatrixXd ba = b.dense() * m;
  EXPECT_LT((ba - Eigen::MatrixXd::Identity(36, 36)).norm(), 1e-8);
  // The solver's conjugate gradient then converges in one iteration.
  ResistanceSolver solver(SolverKind::pcg, 1e-10);
  Eigen::VectorXd rhs(36), x = Eigen::VectorXd::Zero(36);
  for (int k = 0; k < 36; ++k) rhs(k) = std::sin(1.0 + k);
  const SolveReport r = solver.solve(a, rhs, x);
  ASSERT_TRUE(r.ok);
  EXPECT_LE(r.iterations, 1);
  EXPECT_LT((m * x - rhs).norm(), 1e-10 * rhs.norm());
}

TEST(NetworkPreconditioner, SolvesAPackingAtThePaperStiffnessInAFractionOfTheIterations) {
  // The swollen packing with the paper's implicit springs over one step of strain 1e-3 at
  // rate 1e-3 (dt = 1: k_n dt / (6 pi eta_f a) = 5.3e4). The incomplete factor leaves the
  // contact network's soft modes (spheres sliding past each other) to the iterations; the
  // network preconditioner solves the normal couplings exactly, so what the conjugate
  // gradient sees is drag and tangential lubrication, within a few times its block
  // diagonal. Both to a relative residual of 1e-10 on the same right-hand side (measured:
  // 62 against 662 iterations).
  NetworkPreconditioner network;
  const auto [with_incomplete, with_network] =
      iterations_incomplete_and_network(swollen_packing_system(1.0, ContactParams{50000.0, 0.0, 0.0}), network);
  EXPECT_GT(network.rows(), 150);  // every touching pair at least
  ASSERT_GT(with_incomplete, 0);
  ASSERT_GT(with_network, 0);
  EXPECT_LT(5 * with_network, with_incomplete) << with_network << " against " << with_incomplete;
}

TEST(NetworkPreconditioner, WhereItsRemainderIsIndefiniteTheSolverFallsBackToTheIncompleteFactor) {
  // Three particles on a line, 1 - 0 - 2, each pair coupled by -0.6 along x, unit
  // diagonals: A is positive definite (its x part has eigenvalues 1 and 1 +- 0.6 sqrt 2),
  // but taking both couplings out of particle 0's diagonal leaves 1 - 1.2 < 0 there, so
  // the network preconditioner cannot be made and the conjugate gradient must be
  // preconditioned by the incomplete factor instead, and still solve A x = b.
  BlockMatrix a;
  a.n = 3;
  a.diagonal.assign(3, Block6::Identity());
  Block6 off = Block6::Zero();
  off(0, 0) = -0.6;
  for (int j : {1, 2}) {
    a.row.push_back(j);
    a.col.push_back(0);
    a.off.push_back(off);
  }
  NetworkPreconditioner network;
  EXPECT_FALSE(network.compute(a));
  const Eigen::MatrixXd m = dense(a);
  ResistanceSolver solver(SolverKind::pcg, 1e-12);
  Eigen::VectorXd b(18), x = Eigen::VectorXd::Zero(18);
  for (int k = 0; k < 18; ++k) b(k) = 1.0 + 0.1 * k;
  const SolveReport r = solver.solve(a, b, x);
  ASSERT_TRUE(r.ok);
  EXPECT_LT((x - m.ldlt().solve(b)).norm(), 1e-10 * x.norm());
}

TEST(NetworkPreconditioner, IsTheExactInverseOfDragAndStickingContactSprings) {
  // Six particles of radii 0.5 and 0.7 with positive-definite 6x6 blocks, joined by seven
  // sticking contacts: each a normal spring k_n and a tangential one k_t = 2/7 k_n on the
  // relative velocity at the contact point, v = U_i + a_i n x Omega_i - U_j + a_j n x
  // Omega_j (n from j to i), so that A = D + sum_p c_p^T K_p c_p with
  // c_p = [I, a_i [n]x | -I, a_j [n]x] (3 x 12) and K_p = k_n n n^T + k_t (1 - n n^T).
  // The preconditioner must hold each contact's three couplings, the rotations' part of
  // the tangential ones read off the mixed blocks, and so invert A exactly; with the
  // normal rows alone (as before friction had rows), or a wrong sign or lever arm of the
  // rotations' part, B A is far from I.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  BlockMatrix a;
  a.n = 6;
  const double radius[6] = {0.5, 0.7, 0.5, 0.7, 0.5, 0.7};
  for (int i = 0; i < a.n; ++i) {
    Block6 m;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) m(r, c) = g(rng);
    a.diagonal.push_back(m * m.transpose() + Block6::Identity());
  }
  auto cross_matrix = [](const Eigen::Vector3d& n) {
    Eigen::Matrix3d x;
    x << 0, -n.z(), n.y(), n.z(), 0, -n.x(), -n.y(), n.x(), 0;
    return x;
  };
  const int pi[7] = {1, 2, 3, 4, 5, 3, 5}, pj[7] = {0, 1, 2, 3, 4, 0, 1};
  for (int p = 0; p < 7; ++p) {
    Eigen::Vector3d n(g(rng), g(rng), g(rng));
    n.normalize();
    const double k_n = 1e5 * (1.0 + p), k_t = k_n * 2.0 / 7.0;
    const Eigen::Matrix3d k = k_n * n * n.transpose() + k_t * (Eigen::Matrix3d::Identity() - n * n.transpose());
    Eigen::Matrix<double, 3, 6> ci, cj;
    ci << Eigen::Matrix3d::Identity(), radius[pi[p]] * cross_matrix(n);
    cj << -Eigen::Matrix3d::Identity(), radius[pj[p]] * cross_matrix(n);
    a.diagonal[std::size_t(pi[p])] += ci.transpose() * k * ci;
    a.diagonal[std::size_t(pj[p])] += cj.transpose() * k * cj;
    a.row.push_back(pi[p]);
    a.col.push_back(pj[p]);
    a.off.push_back(ci.transpose() * k * cj);
  }
  NetworkPreconditioner b;
  ASSERT_TRUE(b.compute(a));
  EXPECT_EQ(b.rows(), 21);
  const Eigen::MatrixXd m = dense(a);
  const Eigen::MatrixXd ba = b.dense() * m;
  EXPECT_LT((ba - Eigen::MatrixXd::Identity(36, 36)).norm(), 1e-8);
}

TEST(NetworkPreconditioner, HoldsTheStickingContactsOfAFrictionalPackingAtThePaperStiffness) {
  // The packing above with friction (mu = 1, k_t = 2/7 k_n, every spring still zero, so
  // every contact sticks) over one frictional sub-step (strain 6.25e-5 at rate 1e-3:
  // dt = 0.0625, k_t dt / (6 pi eta_f a) = 950). The sticking contacts' tangential springs
  // couple the particles as stiffly as the normal ones; held as rows with them, the
  // conjugate gradient needs a fraction of the incomplete factor's iterations (measured:
  // 20 against 99; with the normal rows alone it took 265).
  int touching = 0;
  const ResistanceSystem sys = swollen_packing_system(0.0625, ContactParams{50000.0, 50000.0 * 2.0 / 7.0, 1.0}, &touching);
  NetworkPreconditioner network;
  const auto [with_incomplete, with_network] = iterations_incomplete_and_network(sys, network);
  EXPECT_GE(network.rows(), 3 * touching);  // three rows per sticking contact
  ASSERT_GT(with_incomplete, 0);
  ASSERT_GT(with_network, 0);
  EXPECT_LT(3 * with_network, with_incomplete) << with_network << " against " << with_incomplete;
}
