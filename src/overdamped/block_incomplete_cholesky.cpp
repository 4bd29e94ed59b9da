#include "overdamped/block_incomplete_cholesky.hpp"

#include <algorithm>
#include <numeric>

namespace rheodem {

bool BlockIncompleteCholesky::compute(const BlockMatrix& a) {
  n_ = a.n;
  // The pattern of L below the diagonal: A's blocks, each under its column (the earlier
  // particle), sorted by row within a column (the updates search them).
  first_.assign(static_cast<std::size_t>(n_) + 1, 0);
  for (int e = 0; e < a.blocks(); ++e) ++first_[std::size_t(a.col[std::size_t(e)]) + 1];
  std::partial_sum(first_.begin(), first_.end(), first_.begin());
  const std::size_t nb = std::size_t(a.blocks());
  std::vector<int> fill(first_.begin(), first_.end() - 1);
  source_.resize(nb);
  for (int e = 0; e < a.blocks(); ++e) source_[std::size_t(fill[std::size_t(a.col[std::size_t(e)])]++)] = e;
  for (int k = 0; k < n_; ++k)
    std::sort(source_.begin() + first_[std::size_t(k)], source_.begin() + first_[std::size_t(k) + 1],
              [&](int x, int y) { return a.row[std::size_t(x)] < a.row[std::size_t(y)]; });
  later_.resize(nb);
  for (std::size_t t = 0; t < nb; ++t) later_[t] = a.row[std::size_t(source_[t])];
  factor_.resize(nb);
  inv_pivot_.resize(std::size_t(n_));
  for (double shift : {0.0, 1e-4, 1e-3, 1e-2, 1e-1, 1.0})
    if (factorise(a, shift)) {
      shift_ = shift;
      return true;
    }
  return false;
}

bool BlockIncompleteCholesky::factorise(const BlockMatrix& a, double shift) {
  std::vector<Block6> pivot(a.diagonal);
  for (Block6& d : pivot) d.diagonal() *= 1.0 + shift;
  for (std::size_t t = 0; t < factor_.size(); ++t) factor_[t] = a.off[std::size_t(source_[t])];  // A_jk
  const Block6 identity = Block6::Identity();
  for (int k = 0; k < n_; ++k) {
    const Eigen::LLT<Block6> llt(pivot[std::size_t(k)]);
    if (llt.info() != Eigen::Success) return false;
    const Block6 inv = llt.matrixL().solve(identity);
    if (!inv.allFinite()) return false;
    inv_pivot_[std::size_t(k)] = inv;
    const int b = first_[std::size_t(k)], e = first_[std::size_t(k) + 1];
    for (int t = b; t < e; ++t) factor_[std::size_t(t)] = factor_[std::size_t(t)] * inv.transpose();  // A_jk L_kk^-T
    // Right-looking update of the later blocks, kept only within A's pattern.
    for (int t1 = b; t1 < e; ++t1) {
      const int j1 = later_[std::size_t(t1)];
      const Block6& l1 = factor_[std::size_t(t1)];
      pivot[std::size_t(j1)].noalias() -= l1 * l1.transpose();
      int s = first_[std::size_t(j1)];
      const int s_end = first_[std::size_t(j1) + 1];
      for (int t2 = t1 + 1; t2 < e; ++t2) {
        const int j2 = later_[std::size_t(t2)];
        while (s < s_end && later_[std::size_t(s)] < j2) ++s;
        if (s == s_end) break;
        if (later_[std::size_t(s)] == j2) factor_[std::size_t(s)].noalias() -= factor_[std::size_t(t2)] * l1.transpose();
      }
    }
  }
  return true;
}

void BlockIncompleteCholesky::solve(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  z = r;
  // L w = r, by columns.
  for (int k = 0; k < n_; ++k) {
    const Vector6 wk = inv_pivot_[std::size_t(k)] * z.segment<6>(6 * k);
    z.segment<6>(6 * k) = wk;
    for (int t = first_[std::size_t(k)]; t < first_[std::size_t(k) + 1]; ++t)
      z.segment<6>(6 * later_[std::size_t(t)]).noalias() -= factor_[std::size_t(t)] * wk;
  }
  // L^T z = w, by rows of L^T (the later blocks already hold z).
  for (int k = n_ - 1; k >= 0; --k) {
    Vector6 s = z.segment<6>(6 * k);
    for (int t = first_[std::size_t(k)]; t < first_[std::size_t(k) + 1]; ++t)
      s.noalias() -= factor_[std::size_t(t)].transpose() * z.segment<6>(6 * later_[std::size_t(t)]);
    z.segment<6>(6 * k).noalias() = inv_pivot_[std::size_t(k)].transpose() * s;
  }
}

Eigen::MatrixXd BlockIncompleteCholesky::dense_factor() const {
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(6 * n_, 6 * n_);
  for (int k = 0; k < n_; ++k) {
    l.block<6, 6>(6 * k, 6 * k) = inv_pivot_[std::size_t(k)].triangularView<Eigen::Lower>().solve(Block6::Identity());
    for (int t = first_[std::size_t(k)]; t < first_[std::size_t(k) + 1]; ++t)
      l.block<6, 6>(6 * later_[std::size_t(t)], 6 * k) = factor_[std::size_t(t)];
  }
  return l;
}

}  // namespace rheodem
