// A CHOLMOD supernodal Cholesky factor of a sparse symmetric matrix (its lower triangle)
// whose symbolic analysis (fill-reducing ordering, elimination tree) is kept while the
// matrices factorised share one sparsity pattern: the direct solver (sparse_solver.hpp)
// and the network preconditioner's S (network_preconditioner.hpp) refactorise matrices
// of an unchanged pattern between neighbour-list rebuilds.
#pragma once

#include <algorithm>
#include <vector>

#include <Eigen/CholmodSupport>

#include "overdamped/block_matrix.hpp"

namespace rheodem {

class CholmodFactor {
 public:
  // Factorises m (its lower triangle), analysing it first if its pattern is not the last
  // one's; `analysed` (optional) is set when it was. False if m is not positive definite.
  bool factorise(const SparseMatrix& m, bool* analysed = nullptr) {
    if (!same_pattern(m)) {
      llt_.analyzePattern(m);
      outer_.assign(m.outerIndexPtr(), m.outerIndexPtr() + m.outerSize() + 1);
      inner_.assign(m.innerIndexPtr(), m.innerIndexPtr() + m.nonZeros());
      held_ = true;
      if (analysed) *analysed = true;
    }
    llt_.factorize(m);
    return llt_.info() == Eigen::Success;
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return llt_.solve(b); }
  bool ok() const { return llt_.info() == Eigen::Success; }

 private:
  bool same_pattern(const SparseMatrix& m) const {
    return held_ && int(outer_.size()) == m.outerSize() + 1 && int(inner_.size()) == m.nonZeros() &&
           std::equal(outer_.begin(), outer_.end(), m.outerIndexPtr()) &&
           std::equal(inner_.begin(), inner_.end(), m.innerIndexPtr());
  }

  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> llt_;
  std::vector<int> outer_, inner_;  // the pattern of the last analysed matrix
  bool held_ = false;
};

}  // namespace rheodem
