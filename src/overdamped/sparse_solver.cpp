#include "overdamped/sparse_solver.hpp"

#include <Eigen/CholmodSupport>

#include <algorithm>
#include <vector>

#include "overdamped/block_incomplete_cholesky.hpp"

namespace rheodem {

struct ResistanceSolver::Impl {
  SolverKind kind;
  double tolerance;
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> cholmod;
  BlockIncompleteCholesky ic;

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
}

ResistanceSolver::~ResistanceSolver() = default;

namespace {
// Preconditioned conjugate gradient (Hestenes-Stiefel); -1 if it does not converge.
int conjugate_gradient(const BlockMatrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                       const BlockIncompleteCholesky& m, double tolerance, int max_iterations) {
  const double target = tolerance * b.norm();
  Eigen::VectorXd q(b.size()), z(b.size());
  a.multiply(x, q);
  Eigen::VectorXd r = b - q;
  if (r.norm() <= target) return 0;
  m.solve(r, z);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  for (int it = 1; it <= max_iterations; ++it) {
    a.multiply(p, q);
    const double alpha = rz / p.dot(q);
    x += alpha * p;
    r -= alpha * q;
    if (r.norm() <= target) return it;
    m.solve(r, z);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return -1;
}
}  // namespace

SolveReport ResistanceSolver::solve(const BlockMatrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  Eigen::VectorXd* xs[] = {&x};
  const Eigen::VectorXd* bs[] = {&b};
  return solve_columns(a, bs, xs, 1);
}

SolveReport ResistanceSolver::solve(const BlockMatrix& a, const Eigen::VectorXd& b1, Eigen::VectorXd& x1,
                                    const Eigen::VectorXd& b2, Eigen::VectorXd& x2) {
  Eigen::VectorXd* xs[] = {&x1, &x2};
  const Eigen::VectorXd* bs[] = {&b1, &b2};
  return solve_columns(a, bs, xs, 2);
}

SolveReport ResistanceSolver::solve_columns(const BlockMatrix& a, const Eigen::VectorXd* const* b,
                                            Eigen::VectorXd* const* x, int count) {
  SolveReport r;
  for (int c = 0; c < count; ++c)
    if (x[c]->size() != b[c]->size()) *x[c] = Eigen::VectorXd::Zero(b[c]->size());
  if (impl_->kind == SolverKind::cholmod) {
    const SparseMatrix m = lower_triangle(a);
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
    if (!impl_->ic.compute(a)) return r;
    r.shift = impl_->ic.shift();
    r.ok = true;
    for (int c = 0; c < count && r.ok; ++c) {
      const int it = conjugate_gradient(a, *b[c], *x[c], impl_->ic, impl_->tolerance, kMaxIterations);
      r.ok = it >= 0;
      r.iterations += r.ok ? it : kMaxIterations;
    }
  }
  Eigen::VectorXd ax;
  for (int c = 0; c < count; ++c) {
    const double bn = b[c]->norm();
    if (bn > 0.0) {
      a.multiply(*x[c], ax);
      r.residual = std::max(r.residual, (ax - *b[c]).norm() / bn);
    }
  }
  return r;
}

}  // namespace rheodem
