#include "overdamped/network_preconditioner.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "overdamped/cholmod_factor.hpp"

namespace rheodem {

NetworkPreconditioner::NetworkPreconditioner() : factor_(std::make_unique<CholmodFactor>()) {}
NetworkPreconditioner::~NetworkPreconditioner() = default;

bool NetworkPreconditioner::compute(const BlockMatrix& a) {
  n_ = a.n;
  pair_.clear();
  first_.clear();
  second_.clear();
  normal_.clear();
  std::vector<double> stiffness;
  // Each pair's normal coupling: the top eigenpair of -sym(A_ij) on the translations,
  // held where it is stiff against the two particles' translational resistance.
  for (int b = 0; b < a.blocks(); ++b) {
    const Eigen::Matrix3d t = a.off[std::size_t(b)].topLeftCorner<3, 3>();
    const Eigen::Matrix3d m = -0.5 * (t + t.transpose());
    if (m.isZero(0.0)) continue;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
    const double k = eig.eigenvalues()(2);
    const double ti = a.diagonal[std::size_t(a.row[std::size_t(b)])].topLeftCorner<3, 3>().trace() / 3;
    const double tj = a.diagonal[std::size_t(a.col[std::size_t(b)])].topLeftCorner<3, 3>().trace() / 3;
    if (!(k > kStiffCoupling * std::sqrt(ti * tj))) continue;
    pair_.push_back(b);
    first_.push_back(a.row[std::size_t(b)]);
    second_.push_back(a.col[std::size_t(b)]);
    normal_.push_back(eig.eigenvectors().col(2));
    stiffness.push_back(k);
  }
  const int rows = int(pair_.size());

  // D: A's diagonal blocks less the couplings C^T K C puts there.
  inv_d_.assign(a.diagonal.begin(), a.diagonal.end());
  for (int p = 0; p < rows; ++p) {
    const Eigen::Matrix3d knn = stiffness[std::size_t(p)] * normal_[std::size_t(p)] * normal_[std::size_t(p)].transpose();
    inv_d_[std::size_t(first_[std::size_t(p)])].topLeftCorner<3, 3>() -= knn;
    inv_d_[std::size_t(second_[std::size_t(p)])].topLeftCorner<3, 3>() -= knn;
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
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(std::size_t(rows) + std::size_t(start.back()) * 4);
  for (int p = 0; p < rows; ++p) t.emplace_back(p, p, 1.0 / stiffness[std::size_t(p)]);
  for (int s = 0; s < n_; ++s) {
    const Eigen::Matrix3d g = inv_d_[std::size_t(s)].topLeftCorner<3, 3>();
    for (int u = start[std::size_t(s)]; u < start[std::size_t(s) + 1]; ++u) {
      const int p = incident[std::size_t(u)];
      const double sp = first_[std::size_t(p)] == s ? 1.0 : -1.0;
      const Eigen::Vector3d gp = g * normal_[std::size_t(p)];
      for (int w = start[std::size_t(s)]; w < start[std::size_t(s) + 1]; ++w) {
        const int q = incident[std::size_t(w)];
        if (q > p) continue;  // the lower triangle
        const double sq = first_[std::size_t(q)] == s ? 1.0 : -1.0;
        t.emplace_back(p, q, sp * sq * normal_[std::size_t(q)].dot(gp));
      }
    }
  }
  SparseMatrix s(rows, rows);
  s.setFromTriplets(t.begin(), t.end());
  return factor_->factorise(s);
}

void NetworkPreconditioner::solve(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  const int rows = int(pair_.size());
  y_.resize(6 * n_);
  for (int i = 0; i < n_; ++i) y_.segment<6>(6 * i).noalias() = inv_d_[std::size_t(i)] * r.segment<6>(6 * i);
  z = y_;
  if (rows == 0) return;
  // s = S^-1 C y, then z = y - D^-1 C^T s.
  s_.resize(rows);
  for (int p = 0; p < rows; ++p)
    s_(p) = normal_[std::size_t(p)].dot(y_.segment<3>(6 * first_[std::size_t(p)]) - y_.segment<3>(6 * second_[std::size_t(p)]));
  s_ = factor_->solve(s_);
  y_.setZero();
  for (int p = 0; p < rows; ++p) {
    const Eigen::Vector3d f = s_(p) * normal_[std::size_t(p)];
    y_.segment<3>(6 * first_[std::size_t(p)]) += f;
    y_.segment<3>(6 * second_[std::size_t(p)]) -= f;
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
