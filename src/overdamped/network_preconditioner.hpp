// Preconditioner of the resistance system (block_matrix.hpp) that solves the pairs' stiff
// normal couplings exactly: the inverse of
//   B^-1 = D + C^T K C,
// where each pair p = (i, j) contributes one row of C, n_p on i's translation and -n_p
// on j's, with stiffness K_p, and D is the block diagonal of what is left, A - C^T K C.
// By the Woodbury identity
//   B = D^-1 - D^-1 C^T S^-1 C D^-1,   S = K^-1 + C D^-1 C^T,
// where S, one row per pair, is factorised exactly (CHOLMOD).
//
// Why: at the paper's stiffness an implicit contact spring k_n dt is ~5e4 times the drag
// and a near-contact squeeze 1/h up to 1e3 times it, all along the pairs' normals. The
// incomplete Cholesky factor (block_incomplete_cholesky.hpp) cannot hold that network's
// extended soft modes (the particles sliding past one another, which the springs do not
// resist): on an N = 300, phi = 0.60 frictionless state its preconditioned condition
// number is 1.4e4, and the conjugate gradient's iterations grow with N. With the normal
// couplings solved exactly, what is left (drag, the tangential and rotational
// lubrication, between particles) is within a few times its block diagonal: the
// condition number of B A there is 8.
//
// K_p and n_p are read off the matrix, not the physics: the largest eigenvalue of the
// symmetric part of -A_ij's translational 3x3 block and its eigenvector. A pair law whose
// block is a normal coupling (the contact spring, the squeeze lubrication, a repulsion)
// is captured whatever its origin; anything else stays in D. A pair has a row where K_p
// exceeds kStiffCoupling times sqrt(t_i t_j), t_i a third of the trace of A_ii's
// translational block: every touching pair, and the squeeze of the closest gaps against
// particles that touch nothing. Weaker pairs (and those listed but not acting) stay in D
// (their off-diagonal part is left to the Krylov iterations): each row costs fill in S's
// factor, and at N = 3000, phi = 0.60 rows for every acting pair took 2.4x fewer
// iterations but made the factor 5x larger and the solve no faster.
//
// The factor of S depends on the pairs' couplings; its symbolic analysis is reused while
// the set of rows is unchanged.
#pragma once

#include <memory>
#include <vector>

#include "overdamped/block_matrix.hpp"

namespace rheodem {

class CholmodFactor;

class NetworkPreconditioner {
 public:
  NetworkPreconditioner();
  ~NetworkPreconditioner();
  NetworkPreconditioner(const NetworkPreconditioner&) = delete;
  NetworkPreconditioner& operator=(const NetworkPreconditioner&) = delete;

  // A pair is held as a row where its normal coupling is stiffer than this share of its
  // particles' translational resistance (above).
  static constexpr double kStiffCoupling = 0.1;

  // Factorises the preconditioner of A; false if D or S is not positive definite.
  bool compute(const BlockMatrix& a);
  // z = B r.
  void solve(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;

  int rows() const { return int(pair_.size()); }  // the pairs held (rows of C)
  // B as a dense matrix (tests).
  Eigen::MatrixXd dense() const;

 private:
  int n_ = 0;
  std::vector<int> pair_;                       // per row: the off-diagonal block it reads
  std::vector<int> first_, second_;             // per row: particles i (+n) and j (-n)
  std::vector<Eigen::Vector3d> normal_;         // per row: n_p
  std::vector<Block6> inv_d_;                   // per particle: D_i^-1
  std::unique_ptr<CholmodFactor> factor_;     // of S
  mutable Eigen::VectorXd y_, s_;               // work space of solve
};

}  // namespace rheodem
