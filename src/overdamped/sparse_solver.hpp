// Solvers for the resistance system R x = b (resistance_matrix.hpp), R symmetric positive
// definite and sparse with 6x6 blocks per pair:
//   cholmod: supernodal Cholesky from SuiteSparse CHOLMOD (through Eigen's wrapper); the
//            symbolic analysis (fill-reducing ordering, elimination tree) is reused
//            while the sparsity pattern is unchanged (between neighbour-list rebuilds);
//   pcg:     conjugate gradient with an incomplete-Cholesky preconditioner (Eigen), warm
//            started from the previous solution, to a relative residual `tolerance`.
// Which is faster depends on N and density: bench/ measures both.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Dense>

#include "overdamped/resistance_matrix.hpp"

namespace rheodem {

enum class SolverKind { cholmod, pcg };

struct SolveReport {
  bool ok = false;
  bool analysed = false;   // a new symbolic analysis was needed
  int iterations = 0;      // pcg
  double residual = 0.0;   // |R x - b| / |b|
};

class ResistanceSolver {
 public:
  explicit ResistanceSolver(SolverKind kind, double tolerance = 1e-10);
  ~ResistanceSolver();
  ResistanceSolver(const ResistanceSolver&) = delete;
  ResistanceSolver& operator=(const ResistanceSolver&) = delete;

  // `lower`: the lower triangle of R. `x` holds the starting guess (pcg) and the answer.
  SolveReport solve(const SparseMatrix& lower, const Eigen::VectorXd& b, Eigen::VectorXd& x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rheodem
