#include "overdamped/sparse_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>

#include <vector>

namespace rheodem {

struct ResistanceSolver::Impl {
  SolverKind kind;
  double tolerance;
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> cholmod;
  Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower, Eigen::IncompleteCholesky<double, Eigen::Lower>> pcg;
  // The pattern of the last analysed matrix (outer index and inner indices).
  std::vector<int> outer, inner;
  bool analysed = false;

  bool same_pattern(const SparseMatrix& m) const {
    if (!analysed || int(outer.size()) != m.outerSize() + 1 || int(inner.size()) != m.nonZeros()) return false;
    return std::equal(outer.begin(), outer.end(), m.outerIndexPtr()) &&
           std::equal(inner.begin(), inner.end(), m.innerIndexPtr());
  }
  void remember(const SparseMatrix& m) {
    outer.assign(m.outerIndexPtr(), m.outerIndexPtr() + m.outerSize() + 1);
    inner.assign(m.innerIndexPtr(), m.innerIndexPtr() + m.nonZeros());
    analysed = true;
  }
};

ResistanceSolver::ResistanceSolver(SolverKind kind, double tolerance) : impl_(std::make_unique<Impl>()) {
  impl_->kind = kind;
  impl_->tolerance = tolerance;
  impl_->pcg.setTolerance(tolerance);
}

ResistanceSolver::~ResistanceSolver() = default;

SolveReport ResistanceSolver::solve(const SparseMatrix& lower, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  SolveReport r;
  SparseMatrix m = lower;
  m.makeCompressed();
  if (!impl_->same_pattern(m)) {
    r.analysed = true;
    if (impl_->kind == SolverKind::cholmod) impl_->cholmod.analyzePattern(m);
    else impl_->pcg.analyzePattern(m);
    impl_->remember(m);
  }
  if (impl_->kind == SolverKind::cholmod) {
    impl_->cholmod.factorize(m);
    if (impl_->cholmod.info() != Eigen::Success) return r;
    x = impl_->cholmod.solve(b);
    r.ok = impl_->cholmod.info() == Eigen::Success;
  } else {
    impl_->pcg.factorize(m);
    if (impl_->pcg.info() != Eigen::Success) return r;
    if (x.size() != b.size()) x = Eigen::VectorXd::Zero(b.size());
    x = impl_->pcg.solveWithGuess(b, x);
    r.iterations = int(impl_->pcg.iterations());
    r.ok = impl_->pcg.info() == Eigen::Success;
  }
  const double bn = b.norm();
  r.residual = bn > 0.0 ? (m.selfadjointView<Eigen::Lower>() * x - b).norm() / bn : 0.0;
  return r;
}

}  // namespace rheodem
