#include "overdamped/contact_jacobian.hpp"

#include <cmath>

namespace rheodem {

namespace {
using M3 = Eigen::Matrix3d;
using Vec = Eigen::Vector3d;

Vec eig(const Vec3& v) { return {v.x, v.y, v.z}; }

M3 cross_matrix(const Vec& n) {
  M3 m;
  m << 0.0, -n.z(), n.y(), n.z(), 0.0, -n.x(), -n.y(), n.x(), 0.0;
  return m;
}
}  // namespace

Eigen::Matrix<double, 6, 6> contact_end_derivative(const Vec3& r_e, double a1, double a2, const Vec3& grown,
                                                   const ContactParams& p) {
  const Vec r = eig(r_e), U = eig(grown);
  const double d = r.norm(), delta = a1 + a2 - d;
  const Vec n = r / d;
  const M3 I = M3::Identity();
  const M3 Q = I - n * n.transpose();
  // The capped spring u_c and its derivatives with respect to r_e and U_g.
  Vec uc = Vec::Zero();
  M3 duc_dr = M3::Zero(), duc_dU = M3::Zero();
  const double len = U.norm();
  const Vec v = U - U.dot(n) * n;
  const double vlen = v.norm();
  const double limit = p.mu * p.k_n * delta;  // the law's Coulomb limit (contact.hpp), times k_t
  if (len == 0.0) {
    // No spring yet: it grows as its in-plane part (to first order, length kept), unless
    // there is no friction to hold it.
    if (limit > 0.0) duc_dU = Q;
  } else if (vlen > 0.0) {
    const Vec t = v / vlen;
    const M3 dv_dU = Q;
    const M3 dv_dr = -(n * (Q * U).transpose() + U.dot(n) * Q) / d;
    const M3 Tt = (I - t * t.transpose()) / vlen;
    const M3 dt_dU = Tt * dv_dU, dt_dr = Tt * dv_dr;
    const bool sliding = p.k_t * p.k_t * len * len > limit * limit;
    if (!sliding) {
      uc = len * t;
      duc_dU = t * U.transpose() / len + len * dt_dU;
      duc_dr = len * dt_dr;
    } else {
      const double L = limit / p.k_t;
      uc = L * t;
      duc_dU = L * dt_dU;
      duc_dr = -(p.mu * p.k_n / p.k_t) * t * n.transpose() + L * dt_dr;
    }
  }
  // (A spring along the normal, vlen = 0 < len, is dropped by the law: u_c = 0 there.)
  const M3 dn_dr = Q / d;
  const M3 N = cross_matrix(n);
  Eigen::Matrix<double, 6, 6> D;
  D.block<3, 3>(0, 0) = p.k_n * (-n * n.transpose() + delta * dn_dr) - p.k_t * duc_dr;
  D.block<3, 3>(0, 3) = -p.k_t * duc_dU;
  // dT = k_t (dn x u_c + n x du_c), dn x u_c = -u_c x dn.
  D.block<3, 3>(3, 0) = p.k_t * (-cross_matrix(uc) * dn_dr + N * duc_dr);
  D.block<3, 3>(3, 3) = p.k_t * N * duc_dU;
  return D;
}

Matrix12 contact_newton_block(const Vec3& r_e, double a1, double a2, const Vec3& grown, bool grew, const Vec3& n_g,
                              const Mat3& drift, double h, const ContactParams& p) {
  const Eigen::Matrix<double, 6, 6> D = contact_end_derivative(r_e, a1, a2, grown, p);
  M3 M;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) M(a, b) = drift(a, b);
  // d(r_e, U_g) / d(U1, W1, U2, W2).
  Eigen::Matrix<double, 6, 12> C = Eigen::Matrix<double, 6, 12>::Zero();
  C.block<3, 3>(0, 0) = h * M;
  C.block<3, 3>(0, 6) = -h * M;
  if (grew) {
    const Vec ng = eig(n_g);
    const M3 Pg = M3::Identity() - ng * ng.transpose();
    const M3 PN = Pg * cross_matrix(ng);
    C.block<3, 3>(3, 0) = h * Pg;
    C.block<3, 3>(3, 3) = (h * a1) * PN;
    C.block<3, 3>(3, 6) = -h * Pg;
    C.block<3, 3>(3, 9) = (h * a2) * PN;
  }
  // The outputs (F1, G1, F2, G2) from (F1, T).
  Eigen::Matrix<double, 12, 6> E = Eigen::Matrix<double, 12, 6>::Zero();
  E.block<3, 3>(0, 0) = M3::Identity();
  E.block<3, 3>(3, 3) = a1 * M3::Identity();
  E.block<3, 3>(6, 0) = -M3::Identity();
  E.block<3, 3>(9, 3) = a2 * M3::Identity();
  return -(E * D * C);
}

void PairBlocks::multiply_add(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  for (std::size_t k = 0; k < block.size(); ++k) {
    const Eigen::Index a = 6 * Eigen::Index(i[k]), b = 6 * Eigen::Index(j[k]);
    Eigen::Matrix<double, 12, 1> xk;
    xk << x.segment<6>(a), x.segment<6>(b);
    const Eigen::Matrix<double, 12, 1> yk = block[k] * xk;
    y.segment<6>(a) += yk.head<6>();
    y.segment<6>(b) += yk.tail<6>();
  }
}

}  // namespace rheodem
