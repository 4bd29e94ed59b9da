// Preconditioner of the resistance system (block_matrix.hpp) that solves the pairs' stiff
// couplings exactly: the inverse of
//   B^-1 = D + C^T K C,
// where each coupling p of a pair (i, j) is one row of C, g_p^i on i's six unknowns and
// g_p^j on j's, with stiffness K_p, and D is the block diagonal of what is left,
// A - C^T K C. By the Woodbury identity
//   B = D^-1 - D^-1 C^T S^-1 C D^-1,   S = K^-1 + C D^-1 C^T,
// where S, one row per coupling, is factorised exactly (CHOLMOD, simplicial).
//
// Why: at the paper's stiffness an implicit contact spring k_n dt is ~5e4 times the drag
// and a near-contact squeeze 1/h up to 1e3 times it, all along the pairs' normals; with
// friction a sticking contact's tangential spring k_t dt = 2/7 k_n dt couples the two
// particles' motions at the contact point as stiffly. The incomplete Cholesky factor
// (block_incomplete_cholesky.hpp) cannot hold that network's extended soft modes (the
// particles sliding and rolling past one another, which the springs do not resist): on
// an N = 300, phi = 0.60 frictionless state its preconditioned condition number is
// 1.4e4, and the conjugate gradient's iterations grow with N. With the stiff couplings
// solved exactly, what is left (drag, the tangential and rotational lubrication, between
// particles) is within a few times its block diagonal: the condition number of B A
// there is 8.
//
// K_p and g_p are read off the matrix, not the physics. The eigenpairs (lambda_k, e_k)
// of the symmetric part of -A_ij's translational 3x3 block give the stiffnesses and
// directions; a coupling of the motions at a contact point (v = c_i x_i + c_j x_j with
// c's translational part +-1, as every pair force applied at a point has) has
// A_ij = c_i^T K c_j, so the rotations' part of each row is read off A_ij's mixed blocks:
//   g^i = (e, -A_ij^{rot,trans} e / lambda),   g^j = (-e, A_ij^{trans,rot}^T e / lambda).
// The squeeze and a normal spring give rows with no rotation; a tangential spring gives
// the lever arms a_i n x e and a_j n x e. A pair has rows where its largest lambda exceeds
// kStiffCoupling times sqrt(t_i t_j), t_i a third of the trace of A_ii's translational
// block (every touching pair, and the squeeze of the closest gaps against particles that
// touch nothing): that one, and its others above kTangentialShare of it (a sticking
// contact's tangential springs; not the tangential lubrication, at most ~0.1 of the
// squeeze). Weaker couplings (and pairs listed but not acting) stay in D (their
// off-diagonal part is left to the Krylov iterations): each row costs fill in S's
// factor, and at N = 3000, phi = 0.60 frictionless rows for every acting pair took 2.4x
// fewer iterations but made the factor 5x larger and the solve no faster.
//
// The factor of S depends on the pairs' couplings; its symbolic analysis is reused while
// the set of rows is unchanged.
#pragma once

#include <limits>
#include <vector>

#include "overdamped/block_matrix.hpp"
#include "overdamped/cholmod_factor.hpp"

namespace rheodem {

class NetworkPreconditioner {
 public:
  NetworkPreconditioner();
  ~NetworkPreconditioner();
  NetworkPreconditioner(const NetworkPreconditioner&) = delete;
  NetworkPreconditioner& operator=(const NetworkPreconditioner&) = delete;

  // A pair has rows where its stiffest coupling exceeds this share of its particles'
  // translational resistance (above).
  static constexpr double kStiffCoupling = 0.1;
  // A pair's other couplings (a sticking contact's tangential springs) are rows where
  // they exceed this share of its stiffest.
  static constexpr double kTangentialShare = 0.2;

  // Factorises the preconditioner of A; false if D or S is not positive definite, or if
  // the factor of S would have more than max_factor_nonzeros nonzeros.
  bool compute(const BlockMatrix& a, double max_factor_nonzeros = std::numeric_limits<double>::infinity());
  // z = B r.
  void solve(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;

  int rows() const { return int(first_.size()); }  // the couplings held (rows of C)
  // The last compute was refused because the factor of S would have been too dense.
  bool too_dense() const { return too_dense_; }
  // B as a dense matrix (tests).
  Eigen::MatrixXd dense() const;

 private:
  int n_ = 0;
  std::vector<int> first_, second_;             // per row: particles i and j
  std::vector<Vector6> on_first_, on_second_;   // per row: g^i and g^j
  std::vector<Block6> inv_d_;                   // per particle: D_i^-1
  SimplicialFactor factor_;                     // of S
  bool too_dense_ = false;
  mutable Eigen::VectorXd y_, s_;               // work space of solve
};

}  // namespace rheodem
