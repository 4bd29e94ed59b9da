#include "overdamped/resistance_matrix.hpp"

#include <vector>

#include "core/constants.hpp"
#include "forces/lubrication_coefficients.hpp"
#include "forces/pair_geometry.hpp"
#include "overdamped/contact_resistance.hpp"

namespace rheodem {

namespace {
using Mat33 = Eigen::Matrix3d;

Mat33 cross_matrix(const Vec3& n) {
  Mat33 m;
  m << 0.0, -n.z, n.y, n.z, 0.0, -n.x, -n.y, n.x, 0.0;
  return m;
}
}  // namespace

Eigen::Matrix<double, 12, 12> pair_resistance(const Vec3& n, const LubricationScalars& r, double factor) {
  Eigen::Matrix<double, 12, 12> b;
  const Eigen::Vector3d v(n.x, n.y, n.z);
  const Mat33 nn = v * v.transpose();
  const Mat33 P = Mat33::Identity() - nn;
  const Mat33 A = r.xa * nn + r.ya * P;
  const Mat33 X = cross_matrix(n);
  // Block (row, column) in units of 3: 0 U1/F1, 1 W1/G1, 2 U2/F2, 3 W2/G2.
  auto put = [&](int i, int j, const Mat33& m) { b.block<3, 3>(3 * i, 3 * j) = factor * m; };
  put(0, 0, A);
  put(0, 1, r.yb11 * X);
  put(0, 2, -A);
  put(0, 3, r.yb21 * X);
  put(1, 0, -r.yb11 * X);
  put(1, 1, r.yc11 * P);
  put(1, 2, r.yb11 * X);
  put(1, 3, r.yc12 * P);
  put(2, 0, -A);
  put(2, 1, -r.yb11 * X);
  put(2, 2, A);
  put(2, 3, -r.yb21 * X);
  put(3, 0, -r.yb21 * X);
  put(3, 1, r.yc12 * P);
  put(3, 2, r.yb21 * X);
  put(3, 3, r.yc22 * P);
  return b;
}

Eigen::Matrix<double, 12, 12> pair_resistance(const Vec3& n, double gap, const LubricationCoefficients& c,
                                              const LubricationParams& p) {
  if (!lubrication_acts(gap, p)) return Eigen::Matrix<double, 12, 12>::Zero();
  return pair_resistance(n, lubrication_scalars(gap, c, p), p.eta_f);
}

namespace {
LubricationScalars operator*(double f, const LubricationScalars& x) {
  return {f * x.xa, f * x.ya, f * x.yb11, f * x.yb21, f * x.yc11, f * x.yc22, f * x.yc12};
}
}  // namespace

std::vector<int> pair_blocks(const PairList& list, int n, BlockMatrix& m) {
  m.row.clear();
  m.col.clear();
  m.off.clear();
  m.row.reserve(std::size_t(list.size()));
  m.col.reserve(std::size_t(list.size()));
  m.off.reserve(std::size_t(list.size()));
  std::vector<int> block(std::size_t(list.size()));
  // The block of partner j of the current particle (a pair listed through two images has
  // one block, the sum of both).
  std::vector<int> slot(std::size_t(n), -1);
  for (int i = 0; i < n; ++i) {
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const int j = list.partner[q];  // j > i (half list)
      int& e = slot[std::size_t(j)];
      if (e < 0) {
        e = m.blocks();
        m.row.push_back(j);
        m.col.push_back(i);
        m.off.push_back(Block6::Zero());
      }
      block[std::size_t(q)] = e;
    }
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) slot[std::size_t(list.partner[q])] = -1;
  }
  return block;
}

void add_pair_block(BlockMatrix& m, int e, int i, int j, const Eigen::Matrix<double, 12, 12>& b) {
  m.diagonal[std::size_t(i)] += b.topLeftCorner<6, 6>();
  m.diagonal[std::size_t(j)] += b.bottomRightCorner<6, 6>();
  m.off[std::size_t(e)] += b.bottomLeftCorner<6, 6>();
}

namespace {

// Adds the pair's 12x12 block of scalars `sc` (normal nrm) to m and, in `rhs`, the pair
// law at the imposed velocities of the two (image) positions.
void add_pair(BlockMatrix& m, int e, Eigen::VectorXd* rhs, const ImposedFlow* flow, const Particles& p, int i, int j,
              const Vec3& shift, const Vec3& r, const Vec3& nrm, const LubricationScalars& sc, bool matrix = true) {
  if (matrix) add_pair_block(m, e, i, j, pair_resistance(nrm, sc, 1.0));
  if (!rhs) return;
  PairKinematics k;
  k.r = r;
  k.a1 = p.radius[i];
  k.a2 = p.radius[j];
  k.U1 = flow->velocity(p.position[i]);
  k.U2 = flow->velocity(p.position[j] + shift);
  k.W1 = k.W2 = flow->angular_velocity;
  const PairForce f = pair_resistance_force(k, nrm, sc, 1.0);
  for (int x = 0; x < 3; ++x) {
    (*rhs)(6 * i + x) += f.force1[x];
    (*rhs)(6 * i + 3 + x) += f.torque1[x];
    (*rhs)(6 * j + x) -= f.force1[x];
    (*rhs)(6 * j + 3 + x) += f.torque2[x];
  }
}
}  // namespace

ResistanceSystem assemble_resistance(const Box& box, const ImposedFlow& flow, const Particles& p,
                                     const PairList& list, bool lubrication, const LubricationParams& lub,
                                     const ImplicitContacts& contacts) {
  const int n = int(p.size());
  ResistanceSystem out;
  out.rhs_E = Eigen::VectorXd::Zero(6 * n);
  BlockMatrix& m = out.R;
  m.n = n;
  m.diagonal.assign(std::size_t(n), Block6::Zero());
  for (int i = 0; i < n; ++i) {
    const double a = p.radius[std::size_t(i)];
    m.diagonal[std::size_t(i)].diagonal() << Eigen::Vector3d::Constant(6.0 * kPi * lub.eta_f * a),
        Eigen::Vector3d::Constant(8.0 * kPi * lub.eta_f * a * a * a);
  }
  // Every listed pair has its block (zero when it does not act), so the pattern changes
  // only with the list, and blocks added later (add_contact_stiffness) find theirs.
  const std::vector<int> block = pair_blocks(list, n, m);
  if (!(lubrication || contacts.acts())) return out;
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    LubricationScalars sc;  // total scalars of the pair, force per velocity
    bool acts = false;
    if (lubrication && lubrication_acts(g.gap, lub)) {
      sc = lub.eta_f * lubrication_scalars(g.gap, lubrication_coefficients(g.a1, g.a2), lub);
      acts = true;
    }
    if (contacts.acts() && g.touching()) {
      const Vec3 spring = contacts.history ? contacts.history->spring[g.q] : Vec3{};
      sc = sc + contact_matrix_scalars(g.a1, g.a2, -g.gap, spring, contacts.dt, contacts.params);
      sc = sc + history_laws_scalars(g.a1, g.a2, -g.gap, contacts.history, g.q, contacts.dt,
                                     contacts.params);  // (none without such laws or with dt = 0)
      acts = true;
    }
    if (acts) add_pair(m, block[std::size_t(g.q)], &out.rhs_E, &flow, p, g.i, g.j, g.shift, g.r, g.n, sc);
  });
  return out;
}

namespace {
// h k_t rho w w^T of a sliding pair (add_contact_stiffness).
Eigen::Matrix<double, 12, 12> sliding_turn(const Vec3& n, const Vec3& capped, const Vec3& grown, double a1, double a2,
                                           double h, const ContactParams& params) {
  const double g = norm(grown);
  if (!(g > 0.0)) return Eigen::Matrix<double, 12, 12>::Zero();
  const double c = h * params.k_t * norm(capped) / g;
  const Vec3 t = capped / norm(capped);
  const Vec3 dir = cross(n, t);
  const Vec3 nxe = cross(n, dir);
  Eigen::Matrix<double, 12, 1> w;
  w << dir.x, dir.y, dir.z, -a1 * nxe.x, -a1 * nxe.y, -a1 * nxe.z, -dir.x, -dir.y, -dir.z, -a2 * nxe.x,
      -a2 * nxe.y, -a2 * nxe.z;
  return c * (w * w.transpose());
}

}  // namespace

Eigen::Matrix<double, 12, 12> contact_stiffness_block(const PairGeometry& g, const Vec3& spring, const Vec3* grown,
                                                      bool grew, double h, const ContactParams& params) {
  const double delta = -g.gap;
  // A pair that touches only at the step's end has grown no spring over it: normal only.
  if (!grew) return pair_resistance(g.n, contact_resistance_scalars(g.a1, g.a2, h * params.k_n, 0.0), 1.0);
  Eigen::Matrix<double, 12, 12> b =
      pair_resistance(g.n, implicit_contact_scalars(g.a1, g.a2, delta, spring, h, params), 1.0);
  if (grown && params.mu > 0.0 && norm2(spring) > 0.0 && contact_at_coulomb_limit(spring, delta, params))
    b += sliding_turn(g.n, spring, *grown, g.a1, g.a2, h, params);
  return b;
}

void add_contact_stiffness(BlockMatrix& m, Eigen::VectorXd* unit_response, const ImposedFlow* unit_flow,
                           const Box& box, const Particles& p, const PairList& list, const ContactHistory& springs,
                           double h, const ContactParams& params, const ContactHistory* grown,
                           const std::vector<char>* also, Eigen::VectorXd* virtual_force) {
  BlockMatrix pattern;
  const std::vector<int> block = pair_blocks(list, int(p.size()), pattern);
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    const std::size_t q = std::size_t(g.q);
    const double delta = -g.gap;
    if (!(delta > 0.0)) {
      if (!also || !(*also)[q]) return;
      add_pair(m, block[q], nullptr, nullptr, p, g.i, g.j, g.shift, g.r, g.n,
               contact_resistance_scalars(g.a1, g.a2, h * params.k_n, 0.0));
      if (virtual_force) {
        const Vec3 f = (params.k_n * delta) * g.n;
        for (int x = 0; x < 3; ++x) {
          (*virtual_force)(6 * g.i + x) += f[x];
          (*virtual_force)(6 * g.j + x) -= f[x];
        }
      }
      return;
    }
    const bool grew = !grown || grown->touching[q];
    // The springs' block, with the flow's response (unit_response) of its linear law; the
    // laws' with a history of their own (none without) on the same footing.
    const Vec3* uncapped = grown ? &grown->spring[q] : nullptr;
    add_pair_block(m, block[q], g.i, g.j, contact_stiffness_block(g, springs.spring[q], uncapped, grew, h, params));
    if (unit_response)
      add_pair(m, block[q], unit_response, unit_flow, p, g.i, g.j, g.shift, g.r, g.n,
               grew ? implicit_contact_scalars(g.a1, g.a2, delta, springs.spring[q], h, params)
                    : contact_resistance_scalars(g.a1, g.a2, h * params.k_n, 0.0),
               /*matrix=*/false);
    if (grew)
      add_pair(m, block[q], unit_response, unit_flow, p, g.i, g.j, g.shift, g.r, g.n,
               history_laws_scalars(g.a1, g.a2, delta, &springs, g.q, h, params));
  });
}

void add_central_stiffness(BlockMatrix& m, const Box& box, const Particles& p, const PairList& list, double h,
                           const InteractionSettings& settings) {
  const std::vector<const CentralLaw*> central = central_laws_in_use(settings);
  if (central.empty()) return;
  BlockMatrix pattern;
  const std::vector<int> block = pair_blocks(list, int(p.size()), pattern);
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    double k = 0.0;
    for (const CentralLaw* law : central)
      if (g.gap <= law->range(settings)) k += law->stiffness(g.gap, settings);
    if (k > 0.0)
      add_pair(m, block[std::size_t(g.q)], nullptr, nullptr, p, g.i, g.j, g.shift, g.r, g.n,
               contact_resistance_scalars(g.a1, g.a2, h * k, 0.0));
  });
}

SparseMatrix symmetric_from_lower(const SparseMatrix& lower) {
  return lower.selfadjointView<Eigen::Lower>();
}

}  // namespace rheodem
