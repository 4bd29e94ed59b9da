// Incomplete block Cholesky factor L L^T ~ A of a block matrix (block_matrix.hpp) with no
// fill beyond A's block pattern (block IC(0)): the preconditioner of the conjugate-gradient
// solve of the resistance system.
//
// Each particle's 6x6 block is factorised exactly (dense Cholesky of its Schur-updated
// diagonal block), so the unlike scales of translation and rotation, and of drag,
// lubrication and implicit contact springs within a pair, need no scaling. Fill between
// two particles that share a neighbour but are not a pair themselves is dropped, so
// L L^T equals A on A's block pattern (exactly, without a shift) and differs from it only
// off the pattern. Particles are eliminated in their own order, which the neighbour list
// sorts spatially: at N = 3000, phi = 0.55, mu = 1 this took fewer iterations than an
// approximate-minimum-degree order (62 against 68 per solve) and no ordering step.
//
// Should a pivot block stop being positive definite (possible for an incomplete factor
// of a matrix that is not an M-matrix), the factorisation restarts with every diagonal
// entry raised by a relative shift (Manteuffel's shifted IC), 1e-4 up to 1: a weaker
// preconditioner, the same solution.
#pragma once

#include <vector>

#include "overdamped/block_matrix.hpp"

namespace rheodem {

class BlockIncompleteCholesky {
 public:
  // Factorises A; false if no shift makes every pivot positive definite.
  bool compute(const BlockMatrix& a);
  // z = (L L^T)^{-1} r.
  void solve(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;

  double shift() const { return shift_; }  // the relative diagonal shift used (0: none)
  // The factor as a dense matrix (tests).
  Eigen::MatrixXd dense_factor() const;

 private:
  bool factorise(const BlockMatrix& a, double shift);

  int n_ = 0;
  double shift_ = 0.0;
  std::vector<Block6> inv_pivot_;  // by particle k: L_kk^{-1} (lower triangular)
  std::vector<int> first_;         // by particle k: its factor blocks L_jk, j > k
  std::vector<int> later_;         // j of each factor block (ascending within k)
  std::vector<int> source_;        // the off-diagonal block of A it comes from
  std::vector<Block6> factor_;     // L_jk
};

}  // namespace rheodem
