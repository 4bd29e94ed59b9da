// A CHOLMOD Cholesky factor of a sparse symmetric matrix (its lower triangle) whose
// symbolic analysis (fill-reducing ordering, elimination tree) is kept while the matrices
// factorised share one sparsity pattern: the direct solver (sparse_solver.hpp) and the
// network preconditioner's S (network_preconditioner.hpp) refactorise matrices of an
// unchanged pattern between neighbour-list rebuilds.
//   SupernodalFactor: the supernodal factorisation (dense BLAS kernels on column
//     blocks), for the resistance matrix itself, whose factor fills in;
//   SimplicialFactor: column by column, for S, whose factor stays sparse: its
//     supernodes are a few columns wide, and the supernodal solve's BLAS calls on them
//     cost more than the arithmetic.
#pragma once

#include <algorithm>
#include <limits>
#include <vector>

#include <Eigen/CholmodSupport>

#include "overdamped/block_matrix.hpp"

namespace rheodem {

template <class Factorisation>
class CholmodFactorOf {
 public:
  // Factorises m (its lower triangle), analysing it first if its pattern is not the last
  // one's; `analysed` (optional) is set when it was. False if m is not positive definite,
  // or if its factor would have more than max_nonzeros nonzeros (then not factorised).
  bool factorise(const SparseMatrix& m, bool* analysed = nullptr,
                 double max_nonzeros = std::numeric_limits<double>::infinity()) {
    if (!same_pattern(m)) {
      llt_.analyzePattern(m);
      outer_.assign(m.outerIndexPtr(), m.outerIndexPtr() + m.outerSize() + 1);
      inner_.assign(m.innerIndexPtr(), m.innerIndexPtr() + m.nonZeros());
      held_ = true;
      factor_nonzeros_ = llt_.cholmod().lnz;
      if (analysed) *analysed = true;
    }
    if (factor_nonzeros_ > max_nonzeros) return false;
    llt_.factorize(m);
    return llt_.info() == Eigen::Success;
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return llt_.solve(b); }
  bool ok() const { return llt_.info() == Eigen::Success; }
  // The nonzeros of the factor (CHOLMOD's count at the last analysis).
  double factor_nonzeros() const { return factor_nonzeros_; }

 private:
  bool same_pattern(const SparseMatrix& m) const {
    return held_ && int(outer_.size()) == m.outerSize() + 1 && int(inner_.size()) == m.nonZeros() &&
           std::equal(outer_.begin(), outer_.end(), m.outerIndexPtr()) &&
           std::equal(inner_.begin(), inner_.end(), m.innerIndexPtr());
  }

  Factorisation llt_;
  std::vector<int> outer_, inner_;  // the pattern of the last analysed matrix
  bool held_ = false;
  double factor_nonzeros_ = 0.0;
};

using SupernodalFactor = CholmodFactorOf<Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower>>;
using SimplicialFactor = CholmodFactorOf<Eigen::CholmodSimplicialLLT<SparseMatrix, Eigen::Lower>>;

}  // namespace rheodem
