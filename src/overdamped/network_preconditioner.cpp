#include "overdamped/network_preconditioner.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>


namespace rheodem {

NetworkPreconditioner::NetworkPreconditioner() = default;
NetworkPreconditioner::~NetworkPreconditioner() = default;

bool NetworkPreconditioner::compute(const BlockMatrix& a, double max_factor_nonzeros) {
  n_ = a.n;
  too_dense_ = false;
  first_.clear();
  second_.clear();
  on_first_.clear();
  on_second_.clear();
  std::vector<double> stiffness;
  // Each pair's couplings: the eigenpairs of -sym(A_ij) on the translations, the first
  // held where it is stiff against the two particles' translational resistance, the
  // others where they are a share of the first; each with the rotations' part of the
  // coupling read off A_ij's mixed blocks.
  for (int b = 0; b < a.blocks(); ++b) {
    const Block6& off = a.off[std::size_t(b)];
    const Eigen::Matrix3d t = off.topLeftCorner<3, 3>();
    const Eigen::Matrix3d m = -0.5 * (t + t.transpose());
    if (m.isZero(0.0)) continue;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
    const double top = eig.eigenvalues()(2);
    const int i = a.row[std::size_t(b)], j = a.col[std::size_t(b)];
    const double ti = a.diagonal[std::size_t(i)].topLeftCorner<3, 3>().trace() / 3;
    const double tj = a.diagonal[std::size_t(j)].topLeftCorner<3, 3>().trace() / 3;
    if (!(top > kStiffCoupling * std::sqrt(ti * tj))) continue;
    for (int k = 2; k >= 0; --k) {
      const double lambda = eig.eigenvalues()(k);
      if (k < 2 && !(lambda > kTangentialShare * top)) break;
      const Eigen::Vector3d e = eig.eigenvectors().col(k);
      Vector6 gi, gj;
      gi << e, -off.bottomLeftCorner<3, 3>() * e / lambda;
      gj << -e, off.topRightCorner<3, 3>().transpose() * e / lambda;
      first_.push_back(i);
      second_.push_back(j);
      on_first_.push_back(gi);
      on_second_.push_back(gj);
      stiffness.push_back(lambda);
    }
  }
  const int rows = int(first_.size());

  // D: A's diagonal blocks less the couplings C^T K C puts there.
  inv_d_.assign(a.diagonal.begin(), a.diagonal.end());
  for (int p = 0; p < rows; ++p) {
    const double k = stiffness[std::size_t(p)];
    const Vector6& gi = on_first_[std::size_t(p)];
    const Vector6& gj = on_second_[std::size_t(p)];
    inv_d_[std::size_t(first_[std::size_t(p)])].noalias() -= k * gi * gi.transpose();
    inv_d_[std::size_t(second_[std::size_t(p)])].noalias() -= k * gj * gj.transpose();
  }
  for (Block6& d : inv_d_) {
    const Eigen::LLT<Block6> llt(d);
    if (llt.info() != Eigen::Success) return false;
    d = llt.solve(Block6::Identity());
  }
  if (rows == 0) return true;

  // S = K^-1 + C D^-1 C^T: rows p, q meet at the particles they share.
  std::vector<int> start(std::size_t(n_) + 1, 0);
  for (int p = 0; p < rows; ++p) {
    ++start[std::size_t(first_[std::size_t(p)]) + 1];
    ++start[std::size_t(second_[std::size_t(p)]) + 1];
  }
  for (int i = 0; i < n_; ++i) start[std::size_t(i) + 1] += start[std::size_t(i)];
  std::vector<int> fill(start.begin(), start.end() - 1), incident(std::size_t(start.back()));
  for (int p = 0; p < rows; ++p) {
    incident[std::size_t(fill[std::size_t(first_[std::size_t(p)])]++)] = p;
    incident[std::size_t(fill[std::size_t(second_[std::size_t(p)])]++)] = p;
  }
  auto at = [&](int p, int s) -> const Vector6& {
    return first_[std::size_t(p)] == s ? on_first_[std::size_t(p)] : on_second_[std::size_t(p)];
  };
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(std::size_t(rows) + std::size_t(start.back()) * 4);
  for (int p = 0; p < rows; ++p) t.emplace_back(p, p, 1.0 / stiffness[std::size_t(p)]);
  for (int s = 0; s < n_; ++s) {
    const Block6& g = inv_d_[std::size_t(s)];
    for (int u = start[std::size_t(s)]; u < start[std::size_t(s) + 1]; ++u) {
      const int p = incident[std::size_t(u)];
      const Vector6 gp = g * at(p, s);
      for (int w = start[std::size_t(s)]; w < start[std::size_t(s) + 1]; ++w) {
        const int q = incident[std::size_t(w)];
        if (q > p) continue;  // the lower triangle
        t.emplace_back(p, q, at(q, s).dot(gp));
      }
    }
  }
  SparseMatrix s(rows, rows);
  s.setFromTriplets(t.begin(), t.end());
  if (factor_.factorise(s, nullptr, max_factor_nonzeros)) return true;
  too_dense_ = factor_.factor_nonzeros() > max_factor_nonzeros;
  return false;
}

void NetworkPreconditioner::solve(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  const int rows = int(first_.size());
  y_.resize(6 * n_);
  for (int i = 0; i < n_; ++i) y_.segment<6>(6 * i).noalias() = inv_d_[std::size_t(i)] * r.segment<6>(6 * i);
  z = y_;
  if (rows == 0) return;
  // s = S^-1 C y, then z = y - D^-1 C^T s.
  s_.resize(rows);
  for (int p = 0; p < rows; ++p)
    s_(p) = on_first_[std::size_t(p)].dot(y_.segment<6>(6 * first_[std::size_t(p)])) +
            on_second_[std::size_t(p)].dot(y_.segment<6>(6 * second_[std::size_t(p)]));
  s_ = factor_.solve(s_);
  y_.setZero();
  for (int p = 0; p < rows; ++p) {
    y_.segment<6>(6 * first_[std::size_t(p)]) += s_(p) * on_first_[std::size_t(p)];
    y_.segment<6>(6 * second_[std::size_t(p)]) += s_(p) * on_second_[std::size_t(p)];
  }
  for (int i = 0; i < n_; ++i) z.segment<6>(6 * i).noalias() -= inv_d_[std::size_t(i)] * y_.segment<6>(6 * i);
}

Eigen::MatrixXd NetworkPreconditioner::dense() const {
  const int size = 6 * n_;
  Eigen::MatrixXd b(size, size);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(size), z;
  for (int c = 0; c < size; ++c) {
    e(c) = 1.0;
    solve(e, z);
    b.col(c) = z;
    e(c) = 0.0;
  }
  return b;
}

}  // namespace rheodem
