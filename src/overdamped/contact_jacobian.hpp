// The exact derivative of a Cundall-Strack contact's force at the end of an inertialess
// step (contact.hpp) with respect to the step's velocities: the Newton matrix of the exact
// implicit springs (sim/inertialess_step.cpp).
//
// Over a step h from a geometry g (the start, or the midpoint), with velocities u relative
// to the flow (translations U, rotations W):
//   - the spring grows with the slip at g, uncapped:  U_g = U_0 + h P_g s_g(u),
//     s_g = U1 - U2 + n_g x (a1 W1 + a2 W2), P_g = I - n_g n_g (contact.hpp);
//   - the pair moves by the exact affine map plus the drift, r_e = r_e0 + h M (U1 - U2),
//     M the drift's factor (identity for Euler, the affine half step for the midpoint);
//   - the law acts at the end: the spring is turned into the plane normal to n_e = r_e/|r_e|
//     keeping its length, p = |U_g| v/|v| with v = U_g - (U_g . n_e) n_e, capped at the
//     Coulomb limit of the end's overlap delta = a1 + a2 - |r_e|:
//       u_c = p                           (k_t |U_g| <= mu k_n delta: it sticks)
//       u_c = (mu k_n delta / k_t) v/|v|  (it slides),
//     F1 = k_n delta n_e - k_t u_c,  G1 = a1 T,  G2 = a2 T,  T = k_t n_e x u_c,  F2 = -F1.
// With Q = I - n_e n_e, t = v/|v| and d = |r_e|:
//   d n_e = Q dr / d,  d delta = -n_e . dr,
//   dv = Q dU - [n_e (Q U_g)^T + (U_g . n_e) Q] dr / d,   dt = (I - t t) dv / |v|,
//   sticking: du_c = t (U_g . dU) / |U_g| + |U_g| dt;
//   sliding:  du_c = (mu k_n / k_t) t d delta + (mu k_n delta / k_t) dt;
//   dF1 = k_n (d delta n_e + delta dn_e) - k_t du_c,  dT = k_t (dn_e x u_c + n_e x du_c).
// Every term is kept. At the paper's stiffness the residual of the force balance is a small
// difference of large spring forces (h k_n times the relative displacements), so terms
// of relative size g h (the drift factor, the turn of the normal over the step) that a
// linearisation at the end geometry alone drops are what decides whether Newton converges.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "core/vec3.hpp"
#include "forces/contact.hpp"

namespace rheodem {

using Matrix12 = Eigen::Matrix<double, 12, 12>;

// d(F1, T) / d(r_e, U_g): the 6x6 derivative of the end's force on particle 1 and of T
// (G1 = a1 T, G2 = a2 T) with respect to the end separation (from 2 to 1) and the grown,
// uncapped spring. Precondition: the pair touches at r_e (a1 + a2 > |r_e|).
Eigen::Matrix<double, 6, 6> contact_end_derivative(const Vec3& r_e, double a1, double a2, const Vec3& grown,
                                                   const ContactParams& p);

// Minus the derivative of the end's forces and torques (rows F1, G1, F2, G2) with respect
// to the velocities relative to the flow (columns U1, W1, U2, W2): the pair's block of the
// Newton matrix. n_g is the normal at the geometry the spring grew at; `grew` false: the
// pair touched only at the step's end, so its spring (zero) does not depend on u.
Matrix12 contact_newton_block(const Vec3& r_e, double a1, double a2, const Vec3& grown, bool grew, const Vec3& n_g,
                              const Mat3& M, double h, const ContactParams& p);

// A part of the Newton matrix held pair by pair, for the product only (GMRES): each pair's
// 12x12 block acting on (U_i, W_i, U_j, W_j).
struct PairBlocks {
  std::vector<int> i, j;
  std::vector<Matrix12> block;

  bool empty() const { return block.empty(); }
  void add(int pi, int pj, const Matrix12& b) {
    i.push_back(pi);
    j.push_back(pj);
    block.push_back(b);
  }
  // y += B x (x and y of size 6N).
  void multiply_add(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
};

}  // namespace rheodem
