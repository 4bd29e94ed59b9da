// Solvers for the resistance system R x = b (resistance_matrix.hpp), R symmetric positive
// definite and sparse with 6x6 blocks per pair:
//   cholmod: supernodal Cholesky from SuiteSparse CHOLMOD (through Eigen's wrapper); the
//            symbolic analysis (fill-reducing ordering, elimination tree) is reused
//            while the sparsity pattern is unchanged (between neighbour-list rebuilds);
//   pcg:     conjugate gradient to a relative residual `tolerance`, started from the
//            caller's guess, preconditioned by an incomplete Cholesky factor (Eigen) of
//            either the matrix itself (factorised at every solve) or of a reference
//            matrix set with set_preconditioner (factorised once and kept, so the cost
//            of the factorisation is shared by every solve until the next reference).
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
  bool analysed = false;   // a new symbolic analysis (or preconditioner) was needed
  int iterations = 0;      // pcg
  double residual = 0.0;   // |R x - b| / |b|
  double shift = 0.0;      // pcg: initial diagonal shift the incomplete factorisation needed
};

class ResistanceSolver {
 public:
  explicit ResistanceSolver(SolverKind kind, double tolerance = 1e-10);
  ~ResistanceSolver();
  ResistanceSolver(const ResistanceSolver&) = delete;
  ResistanceSolver& operator=(const ResistanceSolver&) = delete;

  // `lower`: the lower triangle of R. `x` holds the starting guess (pcg) and the answer.
  SolveReport solve(const SparseMatrix& lower, const Eigen::VectorXd& b, Eigen::VectorXd& x);
  // Two right-hand sides of one matrix (cholmod: one factorisation); iterations are summed,
  // the residual is the larger.
  SolveReport solve(const SparseMatrix& lower, const Eigen::VectorXd& b1, Eigen::VectorXd& x1,
                    const Eigen::VectorXd& b2, Eigen::VectorXd& x2);

  // pcg: precondition every following solve by the incomplete factor of this matrix
  // (lower triangle), until the next call; false if it cannot be factorised.
  bool set_preconditioner(const SparseMatrix& lower);

  // Iterations a pcg solve may take before it is counted as failed.
  static constexpr int kMaxIterations = 5000;

 private:
  SolveReport solve_columns(const SparseMatrix& lower, const Eigen::VectorXd* const* b, Eigen::VectorXd* const* x,
                            int count);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rheodem
