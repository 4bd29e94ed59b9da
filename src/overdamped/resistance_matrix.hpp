// The inertialess force balance as a linear system (issue: overdamped integrator).
// With V = (U_1, W_1, ..., U_N, W_N) the lab-frame velocities (6N unknowns) and V_inf the
// imposed flow's (U_inf(x_i), Omega_inf), the hydrodynamic forces and torques (Stokes drag
// plus pair lubrication, the same laws as the explicit integrator) are affine in V:
//   F_h(V) = -R (V - V_inf) + F_E,
// R the symmetric positive-definite resistance matrix and F_E = F_h(V_inf) the pairs'
// lubrication response to the imposed flow (drag vanishes there). Force balance with the
// contact (and any other) forces F_c, F_h + F_c = 0, is then
//   R (V - V_inf) = F_E + F_c.
// R = diag(6 pi eta_f a I, 8 pi eta_f a^3 I) + sum over lubricated pairs of the 12x12
// block of each pair law (lubrication.hpp), with P = I - n n and [n]x the cross-product
// matrix, per eta_f (rows: force/torque on 1 and 2; columns: U1, W1, U2, W2):
//   F1: [ A,         |YB11|[n]x, -A,         |YB21|[n]x ]      A = XA nn + YA P
//   G1: [ -|YB11|[n]x, YC11 P,    |YB11|[n]x,  YC12 P    ]
//   F2: [ -A,        -|YB11|[n]x, A,        -|YB21|[n]x ]
//   G2: [ -|YB21|[n]x, YC12 P,    |YB21|[n]x,  YC22 P    ]
// symmetric because [n]x^T = -[n]x. Pairs interact across periodic images: the image's
// imposed-velocity offset Gamma H m enters F_E only, never R.
// With contact springs taken implicitly over a step dt (contact_resistance.hpp), each
// touching pair adds the same block with its contact scalars, and F_E their response to
// the imposed flow. R is stored in 6x6 blocks (block_matrix.hpp), one per listed pair,
// acting or not, so its pattern changes only when the neighbour list is rebuilt (a direct
// solver then reuses its analysis between rebuilds).
#pragma once

#include <vector>

#include "box/box.hpp"
#include "forces/contact.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/lubrication.hpp"
#include "forces/pair_geometry.hpp"
#include "forces/pair_laws.hpp"
#include "neighbours/pair_list.hpp"
#include "overdamped/block_matrix.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {

// The 12x12 block of one pair (rows and columns ordered U1, W1, U2, W2), per the table
// above, of resistance scalars r times `factor`.
Eigen::Matrix<double, 12, 12> pair_resistance(const Vec3& n, const LubricationScalars& r, double factor);

// The lubrication block, multiplied by eta_f; zero beyond the lubrication cutoff.
Eigen::Matrix<double, 12, 12> pair_resistance(const Vec3& n, double gap, const LubricationCoefficients& c,
                                              const LubricationParams& p);

// What touching pairs enter into the matrix: their springs over a step dt (dt = 0: none,
// springs explicit) and their dashpots (params.gamma_n, gamma_t; zero: none).
// `history` holds the springs of the listed pairs at these positions (null: every spring
// unloaded, so a contact is sliding only without friction).
struct ImplicitContacts {
  double dt = 0.0;
  ContactParams params;
  const ContactHistory* history = nullptr;

  bool acts() const { return dt > 0.0 || params.has_dashpots(); }
  // The springs alone (the dashpots left out).
  ImplicitContacts springs_only() const {
    ImplicitContacts c = *this;
    c.params.gamma_n = c.params.gamma_t = 0.0;
    return c;
  }
};

struct ResistanceSystem {
  BlockMatrix R;           // 6N x 6N, symmetric
  Eigen::VectorXd rhs_E;   // F_E: hydrodynamic forces and torques at the imposed flow
};

// Assembles R and F_E for the listed pairs (lubrication on or off, implicit contacts or
// not) and Stokes drag.
ResistanceSystem assemble_resistance(const Box& box, const ImposedFlow& flow, const Particles& p,
                                     const PairList& list, bool lubrication, const LubricationParams& lub,
                                     const ImplicitContacts& contacts = {});

// Adds a pair's 12x12 block b (rows and columns U1, W1, U2, W2 of particles i and j) to m,
// whose pair block e (pair_blocks) joins them.
void add_pair_block(BlockMatrix& m, int e, int i, int j, const Eigen::Matrix<double, 12, 12>& b);

// The off-diagonal block pattern of the listed pairs (one block per pair of particles, in
// the order assemble_resistance makes them), set in m; returns each listed pair's block.
std::vector<int> pair_blocks(const PairList& list, int n, BlockMatrix& m);

// Adds to m (of assemble_resistance's pattern for this list) the contact stiffness over a
// step h of every pair touching at these positions, h K: the implicit springs' scalars
// (contact_resistance.hpp; a pair at the Coulomb limit keeps only its normal part) with
// the springs `springs` of the listed pairs. With unit_response, also adds there the
// pairs' response to the motion of unit_flow over h (for stress control: the springs'
// growth per unit rate).
// With `grown`, the springs before the Coulomb cap (grown over the step, uncapped), a
// sliding pair also keeps the stiffness of its force's direction: its tangential force
// -mu k_n delta t turns with the slip across t, by h k_t rho per unit slip along
// e = n x t, rho = |capped| / |grown| (the slip along t does not change it). That is
// h k_t rho w w^T, w the gradient of e . s over (U1, W1, U2, W2): (e, -a1 n x e, -e, -a2 n x e).
// With `also`, a flag per listed pair, the flagged pairs that are apart (overlap delta < 0)
// enter as normal springs too, h k_n n n^T, and their spring force k_n delta n (a tension)
// is added to virtual_force: the linear law of a contact expected to close again.
void add_contact_stiffness(BlockMatrix& m, Eigen::VectorXd* unit_response, const ImposedFlow* unit_flow,
                           const Box& box, const Particles& p, const PairList& list, const ContactHistory& springs,
                           double h, const ContactParams& params, const ContactHistory* grown = nullptr,
                           const std::vector<char>* also = nullptr, Eigen::VectorXd* virtual_force = nullptr);

// The block add_contact_stiffness enters for a touching pair of geometry g (rows and
// columns U1, W1, U2, W2; without the rolling spring): `spring` its capped spring, `grown`
// (null: none given) the spring before the cap, `grew` false for a pair that touches only
// at the step's end (normal only).
Eigen::Matrix<double, 12, 12> contact_stiffness_block(const PairGeometry& g, const Vec3& spring, const Vec3* grown,
                                                      bool grew, double h, const ContactParams& params);

// Adds to m (of assemble_resistance's pattern for this list) the central laws' stiffness
// over a step h (forces/pair_laws.hpp) of every pair in their ranges: h k(gap) n n^T, the
// normal block of a spring of stiffness k = -dF/dh (the turning of its direction is left
// out: a Newton iteration's matrix need not be exact).
void add_central_stiffness(BlockMatrix& m, const Box& box, const Particles& p, const PairList& list, double h,
                           const InteractionSettings& settings);

// Full symmetric matrix from its lower triangle (for tests and dense checks).
SparseMatrix symmetric_from_lower(const SparseMatrix& lower);

}  // namespace rheodem
