#include "overdamped/sparse_solver.hpp"

#include <algorithm>
#include <limits>
#include <vector>

#include "overdamped/block_incomplete_cholesky.hpp"
#include "overdamped/cholmod_factor.hpp"
#include "overdamped/network_preconditioner.hpp"

namespace rheodem {

// GMRES's Krylov basis and work vectors, kept between solves of one size (made afresh, the
// basis's pages were faulted in at every solve).
struct GmresWorkspace {
  static constexpr int kRestart = 60;
  Eigen::MatrixXd V, H;
  Eigen::VectorXd cs, sn, e, w, z, r;
  void fit(Eigen::Index n) {
    if (V.rows() == n) return;
    V.resize(n, kRestart + 1);
    H.resize(kRestart + 1, kRestart);
    cs.resize(kRestart);
    sn.resize(kRestart);
    e.resize(kRestart + 1);
    w.resize(n);
    z.resize(n);
    r.resize(n);
  }
};

struct ResistanceSolver::Impl {
  SolverKind kind;
  double tolerance;
  SupernodalFactor cholmod;
  BlockIncompleteCholesky ic;
  NetworkPreconditioner network;
  GmresWorkspace gmres;

  // pcg: the preconditioner held (of a matrix of `held_size` block rows) for solves that
  // reuse it.
  enum class Held { none, network, incomplete } held = Held::none;
  int held_size = 0;

  // The preconditioner of a, or of the symmetric part a of a GMRES system: the network
  // preconditioner, or the incomplete factor where it cannot be made or its factor of S
  // would have more than max_network_fill nonzeros; with `reuse` the one held. False if
  // neither can be made.
  bool precondition_symmetric(const BlockMatrix& a, bool reuse,
                              double max_network_fill = std::numeric_limits<double>::infinity()) {
    if (reuse && held != Held::none && held_size == a.n) return true;
    held_size = a.n;
    const bool limited = max_network_fill < std::numeric_limits<double>::infinity();
    if (limited && dense_pattern(a)) {
      held = ic.compute(a) ? Held::incomplete : Held::none;
      return held != Held::none;
    }
    if (network.compute(a, max_network_fill)) {
      held = Held::network;
      return true;
    }
    if (network.too_dense()) {
      dense_row.assign(a.row.begin(), a.row.end());
      dense_col.assign(a.col.begin(), a.col.end());
    }
    held = ic.compute(a) ? Held::incomplete : Held::none;
    return held != Held::none;
  }
  // The block pattern (of the neighbour list) at which the network preconditioner's factor
  // was last too dense: until the pattern changes, the incomplete factor is taken without
  // building S again.
  std::vector<int> dense_row, dense_col;
  bool dense_pattern(const BlockMatrix& a) const {
    return !dense_row.empty() && dense_row == a.row && dense_col == a.col;
  }
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
    if (held == Held::network)
      network.solve(r, z);
    else
      ic.solve(r, z);
  }
  double shift() const { return held == Held::incomplete ? ic.shift() : 0.0; }

  // cholmod: the Cholesky factor of a (its analysis reused while the pattern holds; sets
  // r.analysed when it was redone); false if a is not positive definite.
  bool factor_exactly(const BlockMatrix& a, SolveReport& r) { return cholmod.factorise(lower_triangle(a), &r.analysed); }
};

ResistanceSolver::ResistanceSolver(SolverKind kind, double tolerance) : impl_(std::make_unique<Impl>()) {
  impl_->kind = kind;
  impl_->tolerance = tolerance;
}

ResistanceSolver::~ResistanceSolver() = default;

namespace {
// Preconditioned conjugate gradient (Hestenes-Stiefel) to a residual of at most `target`;
// -1 if it does not converge. A zero right-hand side has the solution zero, exactly.
template <class Preconditioner>
int conjugate_gradient(const BlockMatrix& a, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                       const Preconditioner& m, double target, int max_iterations) {
  if (b.isZero(0.0)) {
    x.setZero();
    return 0;
  }
  Eigen::VectorXd q(b.size()), z(b.size());
  a.multiply(x, q);
  Eigen::VectorXd r = b - q;
  if (r.norm() <= target) return 0;
  m(r, z);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  for (int it = 1; it <= max_iterations; ++it) {
    a.multiply(p, q);
    const double alpha = rz / p.dot(q);
    x += alpha * p;
    r -= alpha * q;
    if (r.norm() <= target) return it;
    m(r, z);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return -1;
}
// Restarted GMRES(m) for A + N, A symmetric (N given as a product), preconditioned on the
// right by the incomplete factor of A, so that the Arnoldi residual is that of the system
// itself; to a residual of at most `target`, -1 if it does not converge.
template <class Preconditioner>
int gmres(const BlockMatrix& a, const NonsymmetricPart& extra, const Eigen::VectorXd& b, Eigen::VectorXd& x,
          const Preconditioner& m, double target, int max_iterations, GmresWorkspace& ws) {
  if (b.isZero(0.0)) {
    x.setZero();
    return 0;
  }
  constexpr int kRestart = GmresWorkspace::kRestart;
  auto apply = [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) {
    a.multiply(in, out);
    extra(in, out);
  };
  const Eigen::Index n = b.size();
  ws.fit(n);
  Eigen::MatrixXd& V = ws.V;
  Eigen::MatrixXd& H = ws.H;
  H.setZero();
  Eigen::VectorXd &cs = ws.cs, &sn = ws.sn, &e = ws.e, &w = ws.w, &z = ws.z, &r = ws.r;
  int total = 0;
  while (true) {
    apply(x, r);
    r = b - r;
    double beta = r.norm();
    if (beta <= target) return total;
    if (total >= max_iterations) return -1;
    V.col(0) = r / beta;
    e.setZero();
    e(0) = beta;
    int k = 0;
    for (; k < kRestart && total < max_iterations; ++k, ++total) {
      m(V.col(k), z);
      apply(z, w);
      for (int i = 0; i <= k; ++i) {  // modified Gram-Schmidt
        H(i, k) = w.dot(V.col(i));
        w -= H(i, k) * V.col(i);
      }
      const double next = w.norm();
      H(k + 1, k) = next;
      if (next > 0.0) V.col(k + 1) = w / next;
      for (int i = 0; i < k; ++i) {  // the earlier rotations
        const double t = cs(i) * H(i, k) + sn(i) * H(i + 1, k);
        H(i + 1, k) = -sn(i) * H(i, k) + cs(i) * H(i + 1, k);
        H(i, k) = t;
      }
      const double d = std::hypot(H(k, k), H(k + 1, k));
      cs(k) = H(k, k) / d;
      sn(k) = H(k + 1, k) / d;
      H(k, k) = d;
      H(k + 1, k) = 0.0;
      e(k + 1) = -sn(k) * e(k);
      e(k) = cs(k) * e(k);
      if (std::abs(e(k + 1)) <= target || !(next > 0.0)) {  // converged, or the space is exhausted
        ++k;
        ++total;
        break;
      }
    }
    // x += M^-1 V y, H y = e on the first k rows.
    const Eigen::VectorXd y = H.topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(e.head(k));
    w = V.leftCols(k) * y;
    m(w, z);
    x += z;
  }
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
  r.gmres = true;
  if (x.size() != b.size()) x = Eigen::VectorXd::Zero(b.size());
  int it = -1;
  if (impl_->kind == SolverKind::cholmod) {
    // Preconditioned by the exact factor of the symmetric part, made afresh (a factor held
    // from an earlier Newton iterate, whose contacts had changed, stalled GMRES).
    if (!impl_->factor_exactly(a, r)) return r;
    const auto exact = [this](const Eigen::VectorXd& v, Eigen::VectorXd& z) { z = impl_->cholmod.solve(v); };
    it = gmres(a, extra, b, x, exact, target, kMaxFactoredGmresIterations, impl_->gmres);
  } else {
    if (!impl_->precondition_symmetric(a, reuse_preconditioner, kMaxNetworkFill * 36.0 * a.blocks())) return r;
    r.shift = impl_->shift();
    const auto preconditioner = [this](const Eigen::VectorXd& v, Eigen::VectorXd& z) { impl_->apply(v, z); };
    it = gmres(a, extra, b, x, preconditioner, target, kMaxIncompleteGmresIterations, impl_->gmres);
  }
  r.ok = it >= 0;
  r.iterations = r.ok ? it : impl_->kind == SolverKind::cholmod ? kMaxFactoredGmresIterations : kMaxIncompleteGmresIterations;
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
    if (!impl_->factor_exactly(a, r)) return r;
    for (int c = 0; c < count; ++c) {
      *x[c] = impl_->cholmod.solve(*b[c]);
      if (!impl_->cholmod.ok()) return r;
    }
    r.ok = true;
  } else {
    if (!impl_->precondition_symmetric(a, reuse_preconditioner)) return r;
    r.shift = impl_->shift();
    const auto preconditioner = [this](const Eigen::VectorXd& v, Eigen::VectorXd& z) { impl_->apply(v, z); };
    r.ok = true;
    for (int c = 0; c < count && r.ok; ++c) {
      const double target = targets ? targets[c] : impl_->tolerance * b[c]->norm();
      const int it = conjugate_gradient(a, *b[c], *x[c], preconditioner, target, kMaxIterations);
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
