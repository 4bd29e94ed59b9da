// Solvers for the resistance system R x = b (resistance_matrix.hpp), R symmetric positive
// definite and block-sparse with 6x6 blocks per pair (block_matrix.hpp):
//   cholmod: supernodal Cholesky from SuiteSparse CHOLMOD (through Eigen's wrapper) of
//            R's scalar lower triangle; the symbolic analysis (fill-reducing ordering,
//            elimination tree) is reused while the sparsity pattern is unchanged
//            (between neighbour-list rebuilds);
//   pcg:     conjugate gradient on the block form to a relative residual `tolerance`,
//            started from the caller's guess, preconditioned by the network
//            preconditioner (network_preconditioner.hpp: the pairs' stiff normal
//            couplings solved exactly, the rest by its block diagonal), made afresh at
//            every solve that does not reuse it; where it cannot be made (a block of the
//            diagonal's remainder not positive definite), by the incomplete block Cholesky
//            factor of R (block_incomplete_cholesky.hpp). A preconditioner of the matrix
//            being solved needs far fewer iterations than one kept from the last
//            neighbour-list rebuild (incomplete factor: 62 against 150 per solve at
//            N = 3000, phi = 0.55, mu = 1). The nonsymmetric Newton systems of frictional
//            contacts (GMRES) are preconditioned by the same preconditioner of their
//            symmetric part, which holds the sticking contacts' tangential springs as
//            well as the normal couplings, while its factor of S stays sparse
//            (kMaxNetworkFill); in a denser contact network, by the incomplete factor.
// Which is faster depends on N and density: bench/ measures both.
#pragma once

#include <functional>
#include <memory>

#include <Eigen/Dense>

#include "overdamped/block_matrix.hpp"

namespace rheodem {

enum class SolverKind { cholmod, pcg };

// y += N x for a nonsymmetric part N of a system matrix.
using NonsymmetricPart = std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& y)>;

struct SolveReport {
  bool ok = false;
  bool analysed = false;   // cholmod: a new symbolic analysis was needed
  int iterations = 0;      // pcg
  int newton = 0;          // exact implicit springs: the step's Newton iterations (linear solves)
  bool gmres = false;      // the nonsymmetric solve (GMRES) of the Newton iterations
  double residual = 0.0;   // |R x - b| / |b|
  double shift = 0.0;      // pcg: relative diagonal shift the incomplete factor needed
};

class ResistanceSolver {
 public:
  explicit ResistanceSolver(SolverKind kind, double tolerance = 1e-10);
  ~ResistanceSolver();
  ResistanceSolver(const ResistanceSolver&) = delete;
  ResistanceSolver& operator=(const ResistanceSolver&) = delete;

  // `x` holds the starting guess (pcg) and the answer.
  SolveReport solve(const BlockMatrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x);
  // Two right-hand sides of one matrix (one factorisation); iterations are summed, the
  // residual is the larger.
  SolveReport solve(const BlockMatrix& a, const Eigen::VectorXd& b1, Eigen::VectorXd& x1,
                    const Eigen::VectorXd& b2, Eigen::VectorXd& x2);

  // To a residual |R x - b| of at most `target` (pcg; cholmod solves directly), started
  // from x. With reuse_preconditioner the pcg keeps the incomplete factor of the last
  // matrix it factorised (of the same size): for a sequence of nearby matrices, such as
  // the Newton iterations of one step.
  SolveReport solve_to(const BlockMatrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x, double target,
                       bool reuse_preconditioner = false);
  // The same for the nonsymmetric A + N (N added to a product by `extra`): restarted
  // GMRES preconditioned by the exact factor of A (cholmod) or by the conjugate
  // gradient's preconditioner of A (pcg).
  SolveReport solve_to(const BlockMatrix& a, const NonsymmetricPart& extra, const Eigen::VectorXd& b,
                       Eigen::VectorXd& x, double target, bool reuse_preconditioner = false);

  // GMRES (pcg) takes the network preconditioner while its factor of S has at most this
  // many nonzeros per entry of the matrix's off-diagonal blocks, the incomplete factor
  // beyond. Measured (N = 1000, mu = 1, the paper's stiffness, shear, bench/LOG.md
  // eighteenth round): at phi 0.45 (Z 1.5) the factor has 0.9 per entry and the network
  // preconditioner halves the step's time; at phi 0.55 (Z 2.8) 4.1, and its solves take
  // 2.3x the incomplete factor's time for as many GMRES iterations.
  static constexpr double kMaxNetworkFill = 2.0;
  // Iterations a pcg solve may take before it is counted as failed.
  static constexpr int kMaxIterations = 5000;
  // The same for GMRES preconditioned by the exact factor of the symmetric part (cholmod):
  // ten restarts. Where the symmetric part is a good preconditioner it converges within
  // one; where it is not, more restarts rarely help and the caller takes a shorter step.
  static constexpr int kMaxFactoredGmresIterations = 600;
  // GMRES preconditioned as the conjugate gradient is (pcg): where it stalls, a shorter
  // step costs less than more iterations (with the incomplete factor, before friction's
  // rows: a converging solve took about 220 iterations at N = 1000, mu = 1, the paper's
  // stiffness, and the few that stalled spent half of all iterations at the old cap).
  static constexpr int kMaxIncompleteGmresIterations = 500;

 private:
  // targets: absolute residual per column (null: tolerance times |b|).
  SolveReport solve_columns(const BlockMatrix& a, const Eigen::VectorXd* const* b, Eigen::VectorXd* const* x,
                            int count, const double* targets, bool reuse_preconditioner);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rheodem
