#include "overdamped/sparse_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>

#include <algorithm>
#include <vector>

namespace rheodem {

using IncompleteFactor = Eigen::IncompleteCholesky<double, Eigen::Lower>;


struct ResistanceSolver::Impl {
  SolverKind kind;
  double tolerance;
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> cholmod;
  IncompleteFactor ic;

  bool kept = false;  // ic holds a reference preconditioner (set_preconditioner)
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

  // The incomplete factorisation drops fill-in and can break down (a non-positive pivot)
  // when stiff couplings dominate (implicit contact springs); Eigen then retries with
  // diagonal shifts up to about 0.5 of the scaled diagonal. Start from larger shifts
  // until it succeeds: a weaker preconditioner, the same solution. Returns the shift, or 0.
  double factorise_ic(const SparseMatrix& m) {
    ic.analyzePattern(m);
    for (double shift = 1e-3; shift <= 1e3; shift *= 1e3) {
      ic.setInitialShift(shift);
      ic.factorize(m);
      if (ic.info() == Eigen::Success) return shift;
    }
    return 0.0;
  }
};

ResistanceSolver::ResistanceSolver(SolverKind kind, double tolerance) : impl_(std::make_unique<Impl>()) {
  impl_->kind = kind;
  impl_->tolerance = tolerance;
}

ResistanceSolver::~ResistanceSolver() = default;

bool ResistanceSolver::set_preconditioner(const SparseMatrix& lower) {
  SparseMatrix m = lower;
  m.makeCompressed();
  impl_->kept = impl_->factorise_ic(m) > 0.0;
  return impl_->kept;
}

namespace {
// Preconditioned conjugate gradient (Hestenes-Stiefel) on A = lower + its transpose.
template <class Preconditioner>
int conjugate_gradient(const SparseMatrix& lower, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                       const Preconditioner& m, double tolerance, int max_iterations) {
  const auto a = lower.selfadjointView<Eigen::Lower>();
  const double target = tolerance * b.norm();
  Eigen::VectorXd r = b - a * x;
  if (r.norm() <= target) return 0;
  Eigen::VectorXd z = m.solve(r);
  Eigen::VectorXd p = z;
  Eigen::VectorXd q(b.size());
  double rz = r.dot(z);
  for (int it = 1; it <= max_iterations; ++it) {
    q.noalias() = a * p;
    const double alpha = rz / p.dot(q);
    x += alpha * p;
    r -= alpha * q;
    if (r.norm() <= target) return it;
    z = m.solve(r);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return -1;
}
}  // namespace

SolveReport ResistanceSolver::solve(const SparseMatrix& lower, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  Eigen::VectorXd* xs[] = {&x};
  const Eigen::VectorXd* bs[] = {&b};
  return solve_columns(lower, bs, xs, 1);
}

SolveReport ResistanceSolver::solve(const SparseMatrix& lower, const Eigen::VectorXd& b1, Eigen::VectorXd& x1,
                                    const Eigen::VectorXd& b2, Eigen::VectorXd& x2) {
  Eigen::VectorXd* xs[] = {&x1, &x2};
  const Eigen::VectorXd* bs[] = {&b1, &b2};
  return solve_columns(lower, bs, xs, 2);
}

SolveReport ResistanceSolver::solve_columns(const SparseMatrix& lower, const Eigen::VectorXd* const* b,
                                            Eigen::VectorXd* const* x, int count) {
  SolveReport r;
  SparseMatrix m = lower;
  m.makeCompressed();
  for (int c = 0; c < count; ++c)
    if (x[c]->size() != b[c]->size()) *x[c] = Eigen::VectorXd::Zero(b[c]->size());
  if (impl_->kind == SolverKind::cholmod) {
    if (!impl_->same_pattern(m)) {
      r.analysed = true;
      impl_->cholmod.analyzePattern(m);
      impl_->remember(m);
    }
    impl_->cholmod.factorize(m);
    if (impl_->cholmod.info() != Eigen::Success) return r;
    for (int c = 0; c < count; ++c) {
      *x[c] = impl_->cholmod.solve(*b[c]);
      if (impl_->cholmod.info() != Eigen::Success) return r;
    }
    r.ok = true;
  } else {
    if (!impl_->kept) {
      r.analysed = true;
      r.shift = impl_->factorise_ic(m);
      if (r.shift == 0.0) return r;
    }
    r.ok = true;
    for (int c = 0; c < count && r.ok; ++c) {
      const int it = conjugate_gradient(m, *b[c], *x[c], impl_->ic, impl_->tolerance, kMaxIterations);
      r.ok = it >= 0;
      r.iterations += r.ok ? it : kMaxIterations;
    }
  }
  const auto a = m.selfadjointView<Eigen::Lower>();
  for (int c = 0; c < count; ++c) {
    const double bn = b[c]->norm();
    if (bn > 0.0) r.residual = std::max(r.residual, (a * *x[c] - *b[c]).norm() / bn);
  }
  return r;
}

}  // namespace rheodem
