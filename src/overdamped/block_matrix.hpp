// The resistance matrix (resistance_matrix.hpp) in 6x6 blocks, one per particle pair:
// each particle's velocity and angular velocity are one block of six unknowns, so R is
// a symmetric block-sparse matrix with a dense 6x6 block on the diagonal of every
// particle and one dense 6x6 block per listed pair. Stored as the diagonal blocks and,
// for every pair (row > col), the block A_{row col} (its transpose is A_{col row}).
// Products with dense fixed-size blocks vectorise, where scalar sparse formats spend
// most of their time on indices: the conjugate-gradient solver (sparse_solver.hpp) works
// on this form, CHOLMOD on its scalar lower triangle.
#pragma once

#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

namespace rheodem {

using Block6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

struct BlockMatrix {
  int n = 0;                       // block rows (particles)
  std::vector<Block6> diagonal;    // n blocks, symmetric
  std::vector<int> row, col;       // per off-diagonal block: row > col, each pair once
  std::vector<Block6> off;         // A_{row col}

  int blocks() const { return int(off.size()); }
  // y = A x (x and y of size 6n, distinct).
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
};

// The scalar lower triangle (6n x 6n) with every block's entries stored, zero or not.
SparseMatrix lower_triangle(const BlockMatrix& a);

}  // namespace rheodem
