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
  // pcg: a factor is held (of a matrix of ic_size block rows) for solves that reuse it.
  bool factored = false;
  int ic_size = 0;

  // The incomplete factor of a, or with `reuse` the one held (if of a matrix of a's size);
  // false if a cannot be factorised.
  bool precondition(const BlockMatrix& a, bool reuse) {
    if (reuse && factored && ic_size == a.n) return true;
    factored = ic.compute(a);
    ic_size = a.n;
    return factored;
  }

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
// Preconditioned conjugate gradient (Hestenes-Stiefel) to a residual of at most `target`;
// -1 if it does not converge. A zero right-hand side has the solution zero, exactly.
int conjugate_gradient(const BlockMatrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                       const BlockIncompleteCholesky& m, double target, int max_iterations) {
  if (b.isZero(0.0)) {
    x.setZero();
    return 0;
  }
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
// Preconditioned BiCGSTAB (van der Vorst) for A + N, A symmetric (preconditioned by the
// incomplete factor of A) and N given as a product; -1 if it does not converge.
int bicgstab(const BlockMatrix& a, const NonsymmetricPart& extra, const Eigen::VectorXd& b, Eigen::VectorXd& x,
             const BlockIncompleteCholesky& m, double target, int max_iterations) {
  if (b.isZero(0.0)) {
    x.setZero();
    return 0;
  }
  auto apply = [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) {
    a.multiply(in, out);
    extra(in, out);
  };
  const Eigen::Index n = b.size();
  Eigen::VectorXd r(n), v = Eigen::VectorXd::Zero(n), p = Eigen::VectorXd::Zero(n), ph(n), sh(n), t(n);
  apply(x, r);
  r = b - r;
  if (r.norm() <= target) return 0;
  const Eigen::VectorXd r0 = r;
  double rho = 1.0, alpha = 1.0, omega = 1.0;
  for (int it = 1; it <= max_iterations; ++it) {
    const double rho_next = r0.dot(r);
    if (rho_next == 0.0 || omega == 0.0) return -1;  // breakdown
    p = r + (rho_next / rho) * (alpha / omega) * (p - omega * v);
    m.solve(p, ph);
    apply(ph, v);
    alpha = rho_next / r0.dot(v);
    r -= alpha * v;  // s
    if (r.norm() <= target) {
      x += alpha * ph;
      return it;
    }
    m.solve(r, sh);
    apply(sh, t);
    const double tt = t.dot(t);
    omega = tt > 0.0 ? t.dot(r) / tt : 0.0;
    x += alpha * ph + omega * sh;
    r -= omega * t;
    if (r.norm() <= target) return it;
    rho = rho_next;
  }
  return -1;
}
}  // namespace

SolveReport ResistanceSolver::solve(const BlockMatrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  Eigen::VectorXd* xs[] = {&x};
  const Eigen::VectorXd* bs[] = {&b};
  return solve_columns(a, bs, xs, 1, nullptr, false);
}

SolveReport ResistanceSolver::solve(const BlockMatrix& a, const Eigen::VectorXd& b1, Eigen::VectorXd& x1,
                                    const Eigen::VectorXd& b2, Eigen::VectorXd& x2) {
  Eigen::VectorXd* xs[] = {&x1, &x2};
  const Eigen::VectorXd* bs[] = {&b1, &b2};
  return solve_columns(a, bs, xs, 2, nullptr, false);
}

SolveReport ResistanceSolver::solve_to(const BlockMatrix& a, const NonsymmetricPart& extra, const Eigen::VectorXd& b,
                                       Eigen::VectorXd& x, double target, bool reuse_preconditioner) {
  SolveReport r;
  if (x.size() != b.size()) x = Eigen::VectorXd::Zero(b.size());
  if (!impl_->precondition(a, reuse_preconditioner)) return r;
  r.shift = impl_->ic.shift();
  const int it = bicgstab(a, extra, b, x, impl_->ic, target, kMaxIterations);
  r.ok = it >= 0;
  r.iterations = r.ok ? it : kMaxIterations;
  Eigen::VectorXd ax;
  const double bn = b.norm();
  if (bn > 0.0) {
    a.multiply(x, ax);
    extra(x, ax);
    r.residual = (ax - b).norm() / bn;
  }
  return r;
}

SolveReport ResistanceSolver::solve_to(const BlockMatrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                                       double target, bool reuse_preconditioner) {
  Eigen::VectorXd* xs[] = {&x};
  const Eigen::VectorXd* bs[] = {&b};
  const double targets[] = {target};
  return solve_columns(a, bs, xs, 1, targets, reuse_preconditioner);
}

SolveReport ResistanceSolver::solve_columns(const BlockMatrix& a, const Eigen::VectorXd* const* b,
                                            Eigen::VectorXd* const* x, int count, const double* targets,
                                            bool reuse_preconditioner) {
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
    if (!impl_->precondition(a, reuse_preconditioner)) return r;
    r.shift = impl_->ic.shift();
    r.ok = true;
    for (int c = 0; c < count && r.ok; ++c) {
      const double target = targets ? targets[c] : impl_->tolerance * b[c]->norm();
      const int it = conjugate_gradient(a, *b[c], *x[c], impl_->ic, target, kMaxIterations);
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
