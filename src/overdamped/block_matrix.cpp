#include "overdamped/block_matrix.hpp"

namespace rheodem {

void BlockMatrix::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.resize(6 * n);
  for (int i = 0; i < n; ++i) y.segment<6>(6 * i).noalias() = diagonal[std::size_t(i)] * x.segment<6>(6 * i);
  for (int e = 0; e < blocks(); ++e) {
    const int r = row[std::size_t(e)], c = col[std::size_t(e)];
    y.segment<6>(6 * r).noalias() += off[std::size_t(e)] * x.segment<6>(6 * c);
    y.segment<6>(6 * c).noalias() += off[std::size_t(e)].transpose() * x.segment<6>(6 * r);
  }
}

SparseMatrix lower_triangle(const BlockMatrix& a) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(std::size_t(21 * a.n + 36 * a.blocks()));
  for (int i = 0; i < a.n; ++i)
    for (int y = 0; y < 6; ++y)
      for (int x = y; x < 6; ++x) t.emplace_back(6 * i + x, 6 * i + y, a.diagonal[std::size_t(i)](x, y));
  for (int e = 0; e < a.blocks(); ++e)
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 6; ++x)
        t.emplace_back(6 * a.row[std::size_t(e)] + x, 6 * a.col[std::size_t(e)] + y, a.off[std::size_t(e)](x, y));
  SparseMatrix m(6 * a.n, 6 * a.n);
  m.setFromTriplets(t.begin(), t.end());
  m.makeCompressed();
  return m;
}

}  // namespace rheodem
