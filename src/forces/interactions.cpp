#include "forces/interactions.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <omp.h>

#include "core/natural_log.hpp"
#include "core/parallel.hpp"
#include "core/vec3_lanes.hpp"
#include "forces/drag.hpp"
#include "forces/pair_geometry.hpp"
#include "forces/rolling_resistance.hpp"

namespace rheodem {

void PairBuffers::resize(int pairs) {
  pair.assign(pairs, PairShare{});
  lubrication_force.assign(pairs, Vec3{});
}

namespace {
// Index of radius a among the k radii of `radii`; k if absent. Without branches on the
// radius: in a spatially sorted bidisperse packing the radius of the next particle is a
// coin toss, and a search that branched on it mispredicted about every other particle
// (measured in bench/LOG.md, "Fourth round").
int radius_class_of(const double* radii, int k, double a) {
  int c = k;
  for (int r = k - 1; r >= 0; --r) c = radii[r] == a ? r : c;
  return c;
}

// Assigns each particle the index of its radius in buf.radii, extending the table
// when a new radius appears. Returns false when there are too many distinct radii
// for a table (the pair loop then computes coefficients per pair).
bool classify_radii(const Particles& p, PairBuffers& buf) {
  const int n = int(p.size());
  buf.radius_class.resize(n);
  // Usually every radius is already in the table: look them up in parallel.
  const int known = int(buf.radii.size());
  bool all_known = known > 0;
  if (all_known) {
    const double* const table = buf.radii.data();
    const double* const radius = p.radius.data();
    std::uint8_t* const cls = buf.radius_class.data();
    in_parallel([&] {
      // (locals: the byte stores below may alias anything reached through the closure)
      const double* const t = table;
      const double* const a = radius;
      std::uint8_t* const out = cls;
      const int k = known, count = n;
      bool found = true;
#pragma omp for schedule(static) nowait
      for (int i = 0; i < count; ++i) {
        const int c = radius_class_of(t, k, a[i]);
        out[i] = std::uint8_t(c);
        found = found && c < k;
      }
#pragma omp critical(rheodem_radius_classes)
      all_known = all_known && found;
    });
    if (all_known) return true;
  }
  bool grown = false;
  for (int i = 0; i < n; ++i) {
    const double a = p.radius[i];
    const int k = int(buf.radii.size());
    const int c = radius_class_of(buf.radii.data(), k, a);
    if (c == k) {
      if (k == kMaxRadiusClasses) return false;
      buf.radii.push_back(a);
      grown = true;
    }
    buf.radius_class[i] = std::uint8_t(c);
  }
  if (grown) buf.table = LubricationTable(buf.radii);
  return true;
}

constexpr int kPrefetchAhead = 8;  // pairs
// The per-pair arrays (shares, springs, flags, images, partners) are read and written in
// order, a dozen streams at once with the per-particle ones: more than the hardware
// prefetchers follow, so at large N, where these arrays come from memory, each batch
// waited on its lines (the shares' first writes above all: a line must be read before it
// is written). Each batch asks for the stretch this many pairs ahead (four batches), for
// writing where the loop writes. That pays only where these arrays come from memory; where
// they fit in the last-level cache the prefetches are only more instructions, so they are
// issued from kPrefetchPairArraysFrom pairs on (results do not depend on it; measurements
// in bench/LOG.md).
constexpr int kPairArraysAhead = 256;
constexpr int kPrefetchPairArraysFrom = 1 << 16;
// The second particles' pass does little per pair: it must ask further ahead than the
// pair loop for its scattered reads to arrive in time.
constexpr int kGatherPrefetchAhead = 32;

// The pair loop runs over batches of consecutive particles with at most this many own
// pairs together, in stages (separations, then distances, the lubrication law,
// the contact law), each a loop over the batch's pairs with no dependence between
// iterations: a pair's law is a long chain of dependent operations (square roots, a log,
// divisions), and one pair after another left the processor waiting on each chain.
constexpr int kBatchPairs = 64;

// Workspace of one batch, indexed by the pair's position in the batch (l = q - q0) or,
// for the lubrication stage, by its position k in the list of lubricated pairs.
struct PairBatch {
  std::vector<int> owner;  // i of each pair
  std::vector<int> image;  // image_code of each pair's image of j
  std::vector<Vec3> r, torque1;
  std::vector<double> d2;
  std::vector<int> within, lubricated, touching, central;  // pairs within reach / lubricated / in contact / in a central law's range
  // The lubrication stage's inputs in the order of `lubricated`, and the contact stage's in
  // the order of `touching`, four consecutive pairs loaded into SIMD lanes at once: the
  // normal's components, the gap, xi and ln(1/xi); the overlap and (lanes) the radii.
  std::vector<double> nx, ny, nz, lub_gap, contact_nx, contact_ny, contact_nz, overlap, contact_a1, contact_a2;
  // The lanes' geometry of every pair in batch order (between its two passes), and for
  // each group of four the lanes lubricated and touching.
  std::vector<double> pair_nx, pair_ny, pair_nz, pair_gap, pair_xi, pair_a1, pair_a2;
  std::vector<int> group_bits;
  std::vector<const LubricationCoefficients*> coefficients;
  std::vector<LubricationCoefficients> own_coefficients;  // untabulated radii
  std::vector<double> xi, log_inv_xi;
  std::vector<double> central_nx, central_ny, central_nz, central_gap;  // in the order of `central`

  // Room for m pairs and the lanes' stores of a last group of four.
  void reserve(int pairs) {
    const int m = pairs + 4;
    if (int(owner.size()) >= m) return;
    for (auto* v : {&owner, &image, &within, &lubricated, &touching, &central}) v->resize(m);
    for (auto* v : {&r, &torque1}) v->resize(m);
    for (auto* v : {&d2, &nx, &ny, &nz, &lub_gap, &contact_nx, &contact_ny, &contact_nz, &overlap, &contact_a1,
                    &contact_a2, &xi, &log_inv_xi, &pair_nx, &pair_ny, &pair_nz, &pair_gap, &pair_xi, &pair_a1,
                    &pair_a2, &central_nx, &central_ny, &central_nz, &central_gap})
      v->resize(m);
    group_bits.resize(m / 2 + 2);
    coefficients.resize(m);
    own_coefficients.resize(m);
  }
};

// One per thread, kept between calls (no allocation in the time loop once grown).
PairBatch& thread_batch() {
  thread_local PairBatch batch;
  return batch;
}

struct ParticleRange {  // [begin, end)
  int begin, end;
};

// The calling thread's contiguous share of [0, n) with equal work in the pair loop, a
// particle counted as kParticleWork pairs it owns (a rough ratio of their costs; 0 to 2
// measured alike). Equal numbers of particles are not equal work: a half list gives each
// pair to its lower index, so the first thread owns the pairs across both of its
// boundaries (with the next thread's particles and, through the periodic cell, with the
// last thread's), the last thread none across its boundaries, so with equal particle
// counts the other threads wait for the first at the pair loop's end. The passes over
// particles alone (integrator, second-particle sums) keep OpenMP's static split; the few
// particles between the two splits cost less moving between cores than the imbalance did
// (bench/LOG.md, "Sixth round").
constexpr double kParticleWork = 0.5;
ParticleRange balanced_share(int n, const int* first, const double* weight) {
  const int threads = omp_get_num_threads(), t = omp_get_thread_num();
  auto work_before = [&](int i) { return first[i] + kParticleWork * i; };  // of particles [0, i)
  double total_weight = 0.0;
  for (int k = 0; k < threads; ++k) total_weight += weight[k];
  auto split = [&](int k) {
    if (k == 0) return 0;
    if (k == threads) return n;
    double before = 0.0;
    for (int m = 0; m < k; ++m) before += weight[m];
    const double target = work_before(n) * (before / total_weight);
    int lo = 0, hi = n;  // the first i with work_before(i) >= target
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (work_before(mid) < target) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  };
  return {split(t), split(t + 1)};
}

// Moves work from the threads that took longest in the pair loop to the others: each
// weight is scaled by the square root of (mean time / its time), a damped step towards
// equal times, at most by a factor 1.2 per evaluation.
void rebalance(PairBuffers& buf) {
  const int threads = int(buf.thread_weight.size());
  if (threads < 2) return;
  double mean = 0.0;
  for (double s : buf.thread_seconds) mean += s / threads;
  if (!(mean > 0.0)) return;
  double total = 0.0;
  for (int t = 0; t < threads; ++t) {
    const double ratio = buf.thread_seconds[t] > 0.0 ? mean / buf.thread_seconds[t] : 1.2;
    buf.thread_weight[t] *= std::clamp(std::sqrt(ratio), 1.0 / 1.2, 1.2);
    total += buf.thread_weight[t];
  }
  for (double& w : buf.thread_weight) w *= threads / total;
}

// The particle arrays the pair loop reads.
struct ParticleView {
  const Vec3* x;
  const double* a;
  const Vec3* U;
  const Vec3* W;
};

// The radii and velocities of pair (i, j) (the laws take the geometry apart: k.r is not set).
inline PairKinematics kinematics(const ParticleView& p, int i, int j, const Vec3& velocity_shift) {
  PairKinematics k;
  k.a1 = p.a[i];
  k.a2 = p.a[j];
  k.U1 = p.U[i];
  k.U2 = p.U[j] + velocity_shift;
  k.W1 = p.W[i];
  k.W2 = p.W[j];
  return k;
}

// Asks for the data of the partner of pair q + kPrefetchAhead: partners owned by the other
// thread (or out of cache at large N) cost hundreds of ns if the loads wait until needed.
// Always inlined: GCC 12 finds a function whose only effects are prefetches "const" and
// deletes calls to it before inlining (a plain inline helper left no prefetch in the loop).
[[gnu::always_inline]] inline void prefetch_partner_ahead(const ParticleView& p, const int* partner, int q,
                                                          int pairs_total) {
  if (q + kPrefetchAhead >= pairs_total) return;
  const int j = partner[q + kPrefetchAhead];
  __builtin_prefetch(&p.x[j]);
  __builtin_prefetch(&p.U[j]);
  __builtin_prefetch(&p.W[j]);
}

// Asks for the cache lines of [from, to) (for writing: exclusive, so that the write does
// not wait for the line either).
template <bool ForWrite>
[[gnu::always_inline]] inline void prefetch_lines(const void* from, const void* to) {
  constexpr std::uintptr_t kLine = 64;
  const std::uintptr_t end = reinterpret_cast<std::uintptr_t>(to);
  for (std::uintptr_t c = reinterpret_cast<std::uintptr_t>(from) & ~(kLine - 1); c < end; c += kLine)
    __builtin_prefetch(reinterpret_cast<const void*>(c), ForWrite ? 1 : 0);
}

// owner[l] = i for the pairs l = q - first[i0] of particles i0..i1-1, without a loop per
// particle: its exit depends on how many pairs the particle owns (0 to ~8, a coin toss to
// the branch predictor, which cost a misprediction per particle). Each particle after
// the first marks where its pairs begin (several marks at one place for particles without
// pairs), and a running sum of the marks counts the particles passed. owner has room for
// first[i1] - first[i0] + 1 entries.
inline void note_owners(const int* first, int i0, int i1, int* owner) {
  const int q0 = first[i0], m = first[i1] - q0;
  for (int l = 0; l <= m; ++l) owner[l] = 0;
  for (int i = i0 + 1; i < i1; ++i) ++owner[first[i] - q0];
  int i = i0;
  for (int l = 0; l < m; ++l) {
    i += owner[l];
    owner[l] = i;
  }
}

// For each set of four lanes (bit s: lane s), which lanes to move to the front, in order,
// to list only those: as 32-bit halves of doubles (for a permute of four doubles) and as
// lane numbers; and how many.
struct LeftPack {
  alignas(32) std::int32_t halves[16][8];
  alignas(16) std::int32_t lane[16][4];
  int count[16];
};
constexpr LeftPack make_left_pack() {
  LeftPack t{};
  for (int m = 0; m < 16; ++m) {
    int k = 0;
    for (int s = 0; s < 4; ++s)
      if ((m >> s) & 1) {
        t.halves[m][2 * k] = 2 * s;
        t.halves[m][2 * k + 1] = 2 * s + 1;
        t.lane[m][k] = s;
        ++k;
      }
    t.count[m] = k;
  }
  return t;
}
constexpr LeftPack kLeftPack = make_left_pack();

// What the geometry stage reads and writes for a batch's pairs l (pair q = q0 + l).
struct GeometryStage {
  ParticleView p;
  const int* owner;  // of the batch's pairs: owner[l], and so the arrays below
  const int* partner;
  const PairImage* image;
  const Vec3* shift_of;
  double reach_beyond_contact, h_cut, h_min;
  bool lubrication, contacts;
  int* image_code;
  int* lubricated;
  double *nx, *ny, *nz, *xi;
  int* touching;
  double *contact_nx, *contact_ny, *contact_nz, *overlap, *contact_a1, *contact_a2;
  Vec3* torque1;
  PairShare* share;
  std::uint8_t* touching_flag;
  Vec3* spring;
  std::uint8_t* sliding_flag;
  Vec3* contact_force;  // the history's (null: not kept)
  double *pair_nx, *pair_ny, *pair_nz, *pair_gap, *pair_xi, *pair_a1, *pair_a2;
  int* group_bits;
  // Each particle's radius class and the classes' radii (null: radii untabulated): the
  // radii are read through the classes, one byte per particle (an array that stays in
  // cache, where the radii's own is 8 bytes per particle and its lines miss at large N).
  const std::uint8_t* radius_class;
  const double* class_radius;
};

// The geometry pass of geometry_in_lanes for pairs l..l+3 (Full) or l..m-1, the lanes
// past m repeating pair m - 1.
template <bool Full, bool ByClass>
[[gnu::target("avx2"), gnu::always_inline]] inline void geometry_group(const GeometryStage& st, int l, int m) {
  const int valid = Full ? 4 : m - l;
  int li[4], i[4], j[4], code[4];
  for (int s = 0; s < 4; ++s) {
    li[s] = Full ? l + s : std::min(l + s, m - 1);
    i[s] = st.owner[li[s]];
    j[s] = st.partner[li[s]];
    code[s] = st.image[li[s]].code();
  }
  const Vec3Lanes x_i = load_lanes(&st.p.x[i[0]], &st.p.x[i[1]], &st.p.x[i[2]], &st.p.x[i[3]]);
  const Vec3Lanes x_j = load_lanes(&st.p.x[j[0]], &st.p.x[j[1]], &st.p.x[j[2]], &st.p.x[j[3]]);
  const Vec3Lanes shift =
      load_lanes(&st.shift_of[code[0]], &st.shift_of[code[1]], &st.shift_of[code[2]], &st.shift_of[code[3]]);
  const Vec3Lanes r = x_i - (x_j + shift);
  const auto radius = [&](int k) { return ByClass ? st.class_radius[st.radius_class[k]] : st.p.a[k]; };
  const Lanes a_i{radius(i[0]), radius(i[1]), radius(i[2]), radius(i[3])};
  const Lanes a_j{radius(j[0]), radius(j[1]), radius(j[2]), radius(j[3])};
  const Lanes a_sum = a_i + a_j;
  const Lanes reach = a_sum + st.reach_beyond_contact;
  const Lanes d2 = norm2(r);
  const LanesMask within = d2 <= reach * reach;
  const Lanes dist = square_root(d2);
  const Lanes inv = 1.0 / dist;  // as Vec3's operator/
  const Vec3Lanes n{r.x * inv, r.y * inv, r.z * inv};
  const Lanes g = dist - a_sum;
  const Lanes xi = (g < st.h_min ? Lanes{} + st.h_min : g) * (2.0 / a_sum);
  const int valid_bits = (1 << valid) - 1;
  const int lub_bits = st.lubrication ? lane_bits(within & (g <= st.h_cut)) & valid_bits : 0;
  const int touch_bits = st.contacts ? lane_bits(within & (g < 0.0)) & valid_bits : 0;
  store_lanes(st.pair_nx + l, n.x);
  store_lanes(st.pair_ny + l, n.y);
  store_lanes(st.pair_nz + l, n.z);
  store_lanes(st.pair_gap + l, g);
  store_lanes(st.pair_xi + l, xi);
  store_lanes(st.pair_a1 + l, a_i);
  store_lanes(st.pair_a2 + l, a_j);
  st.group_bits[l / 2] = lub_bits;
  st.group_bits[l / 2 + 1] = touch_bits;
  for (int s = 0; s < valid; ++s) {
    st.image_code[l + s] = code[s];
    st.torque1[l + s] = Vec3{};
    st.share[l + s] = PairShare{};
    // A contact that opens forgets its spring (and its kept force). Only those: a pair that
    // does not touch has a zero spring from the step it opened on (the history's invariant),
    // and few open in a step, so the branch is rarely taken and the springs are not all
    // rewritten.
    const std::uint8_t was = st.touching_flag[l + s], now = std::uint8_t((touch_bits >> s) & 1);
    st.touching_flag[l + s] = now;
    if (was > now) {
      st.spring[l + s] = Vec3{};
      st.sliding_flag[l + s] = 0;
      if (st.contact_force != nullptr) st.contact_force[l + s] = Vec3{};
    }
  }
}

// The lists of lubricated and touching pairs from the groups' geometry (the second pass:
// the lists' lengths carry from group to group, so this short chain is kept apart from the
// square roots and divisions of the first).
[[gnu::target("avx2"), gnu::always_inline]] inline void list_group(const GeometryStage& st, int l, int& lubricated,
                                                                   int& touching) {
  const int lub_bits = st.group_bits[l / 2], touch_bits = st.group_bits[l / 2 + 1];
  const std::int32_t* const lub = kLeftPack.halves[lub_bits];
  store_lanes(st.nx + lubricated, permute_halves(load_lanes(st.pair_nx + l), lub));
  store_lanes(st.ny + lubricated, permute_halves(load_lanes(st.pair_ny + l), lub));
  store_lanes(st.nz + lubricated, permute_halves(load_lanes(st.pair_nz + l), lub));
  store_lanes(st.xi + lubricated, permute_halves(load_lanes(st.pair_xi + l), lub));
  store_lane_numbers(st.lubricated + lubricated, l, kLeftPack.lane[lub_bits]);
  lubricated += kLeftPack.count[lub_bits];
  const std::int32_t* const touch = kLeftPack.halves[touch_bits];
  store_lanes(st.contact_nx + touching, permute_halves(load_lanes(st.pair_nx + l), touch));
  store_lanes(st.contact_ny + touching, permute_halves(load_lanes(st.pair_ny + l), touch));
  store_lanes(st.contact_nz + touching, permute_halves(load_lanes(st.pair_nz + l), touch));
  store_lanes(st.overlap + touching, permute_halves(-load_lanes(st.pair_gap + l), touch));
  store_lanes(st.contact_a1 + touching, permute_halves(load_lanes(st.pair_a1 + l), touch));
  store_lanes(st.contact_a2 + touching, permute_halves(load_lanes(st.pair_a2 + l), touch));
  store_lane_numbers(st.touching + touching, l, kLeftPack.lane[touch_bits]);
  touching += kLeftPack.count[touch_bits];
}

// Stages 1 and 2 of the pair loop (separation, then distance, normal and gap of the pairs
// within reach; the lubricated and the touching ones listed and the touching flagged) for
// four pairs at a time in AVX lanes, every pair's distance taken (the lanes are cheaper
// than listing first), and each lubricated pair's xi (lubrication_xi: inv_mean_radius is
// 2 / (a1 + a2)): bit for bit what the scalar stages give. (Compiled without FMA: which
// pairs touch, and their overlaps, must be what the scalar code elsewhere computes from the
// same positions; with fused multiply-adds here, stress control with dashpots missed its
// target by 2e-4 in StressControl.MeasuredStressEqualsTheTargetEveryStepWithExplicitSprings,
// its linear response and the pair loop no longer seeing the same contacts.) Lists the
// lubricated and touching pairs of [0, m) and returns their numbers.
[[gnu::target("avx2")]] void geometry_in_lanes(const GeometryStage& stage, int m, int& lubricated_count,
                                               int& touching_count) {
  const GeometryStage st = stage;
  int lubricated = 0, touching = 0, l = 0;
  if (st.radius_class != nullptr) {
    for (; l + 4 <= m; l += 4) geometry_group<true, true>(st, l, m);
    if (l < m) geometry_group<false, true>(st, l, m);
  } else {
    for (; l + 4 <= m; l += 4) geometry_group<true, false>(st, l, m);
    if (l < m) geometry_group<false, false>(st, l, m);
  }
  for (l = 0; l < m; l += 4) list_group(st, l, lubricated, touching);
  lubricated_count = lubricated;
  touching_count = touching;
}

// What the lubrication law reads and writes for a batch's lubricated pairs k (in the
// order of `lubricated`): pair l = lubricated[k] of the batch, q = q0 + l of the list.
struct LubricationStage {
  ParticleView p;
  const int* owner;
  const int* partner;  // of the batch's pairs: partner[l]
  const int* image_code;
  const Vec3* velocity_shift_of;
  const int* lubricated;
  const double *nx, *ny, *nz, *xi, *log_inv_xi;
  // The coefficients of pair k: by the radius classes of its particles from `table`, or
  // (untabulated radii) coefficients[k].
  bool by_table;
  LubricationTable::View table;
  const std::uint8_t* radius_class;
  const LubricationCoefficients* const* coefficients;
  double eta_f;
  PairShare* share;  // of the batch's pairs: share[l]
  Vec3* torque1;
  Vec3* lubrication_force;  // of the batch's pairs: lubrication_force[l] (null: not kept)
};

[[gnu::always_inline]] inline const LubricationCoefficients* coefficients_of(const LubricationStage& st, int k, int i,
                                                                             int j) {
  return st.by_table ? &st.table(st.radius_class[i], st.radius_class[j]) : st.coefficients[k];
}

// The law for lubricated pairs [begin, end), one after another.
[[gnu::always_inline]] inline void lubricate_pairs(const LubricationStage& st, int begin, int end) {
  for (int k = begin; k < end; ++k) {
    const int l = st.lubricated[k];
    const int i = st.owner[l], j = st.partner[l];
    const PairKinematics kin = kinematics(st.p, i, j, st.velocity_shift_of[st.image_code[l]]);
    const Vec3 n{st.nx[k], st.ny[k], st.nz[k]};
    const PairForce lf = pair_resistance_force(
        kin, n, lubrication_scalars_at(st.xi[k], st.log_inv_xi[k], *coefficients_of(st, k, i, j)), st.eta_f);
    st.share[l].force = lf.force1;
    if (st.lubrication_force != nullptr) st.lubrication_force[l] = lf.force1;
    st.torque1[l] = lf.torque1;
    st.share[l].torque2 = lf.torque2;
  }
}

static_assert(offsetof(LubricationCoefficients, xa_log) == offsetof(LubricationCoefficients, xa_sq) + 8 &&
              offsetof(LubricationCoefficients, ya) == offsetof(LubricationCoefficients, xa_sq) + 16 &&
              offsetof(LubricationCoefficients, yb11) == offsetof(LubricationCoefficients, xa_sq) + 24 &&
              offsetof(LubricationCoefficients, yc11) == offsetof(LubricationCoefficients, yb21) + 8 &&
              offsetof(LubricationCoefficients, yc22) == offsetof(LubricationCoefficients, yb21) + 16 &&
              offsetof(LubricationCoefficients, yc12) == offsetof(LubricationCoefficients, yb21) + 24,
              "the lanes load the law's coefficients four by four");

// The velocities of four pairs' particles in lanes: U1, W1 of the first particles i,
// U2 (with the imposed flow's difference across the cell for pair l's image) and W2 of
// the second particles j.
struct VelocitiesLanes {
  Vec3Lanes U1, U2, W1, W2;
};
[[gnu::target("avx2,fma"), gnu::always_inline]] inline VelocitiesLanes velocities_in_lanes(
    const ParticleView& p, const Vec3* velocity_shift_of, const int* image_code, const int l[4], const int i[4],
    const int j[4]) {
  VelocitiesLanes v;
  v.U1 = load_lanes(&p.U[i[0]], &p.U[i[1]], &p.U[i[2]], &p.U[i[3]]);
  v.W1 = load_lanes(&p.W[i[0]], &p.W[i[1]], &p.W[i[2]], &p.W[i[3]]);
  v.W2 = load_lanes(&p.W[j[0]], &p.W[j[1]], &p.W[j[2]], &p.W[j[3]]);
  v.U2 = load_lanes(&p.U[j[0]], &p.U[j[1]], &p.U[j[2]], &p.U[j[3]]) +
         load_lanes(&velocity_shift_of[image_code[l[0]]], &velocity_shift_of[image_code[l[1]]],
                    &velocity_shift_of[image_code[l[2]]], &velocity_shift_of[image_code[l[3]]]);
  return v;
}

// Lubricated pairs k..k+3 in AVX lanes (core/vec3_lanes.hpp); the last group of a batch
// (not Full) has lanes past `count`, which repeat pair count - 1 and write to a sink; Keep:
// each force is also stored in st.lubrication_force for the stress.
template <bool Full, bool Keep>
[[gnu::target("avx2,fma"), gnu::always_inline]] inline void lubricate_group(const LubricationStage& st, int k,
                                                                             int count, const Lanes& eta_f) {
  int kk[4], l[4], i[4], j[4];
  for (int s = 0; s < 4; ++s) {
    kk[s] = Full ? k + s : std::min(k + s, count - 1);
    l[s] = st.lubricated[kk[s]];
    i[s] = st.owner[l[s]];
    j[s] = st.partner[l[s]];
  }
  const VelocitiesLanes v = velocities_in_lanes(st.p, st.velocity_shift_of, st.image_code, l, i, j);
  const Vec3Lanes n{load_lanes(st.nx + k), load_lanes(st.ny + k), load_lanes(st.nz + k)};
  const LubricationCoefficients* c[4];
  for (int s = 0; s < 4; ++s) c[s] = coefficients_of(st, kk[s], i[s], j[s]);
  LubricationCoefficientsOf<Lanes> cl;
  Lanes group[4];
  load_lanes_transposed(&c[0]->xa_sq, &c[1]->xa_sq, &c[2]->xa_sq, &c[3]->xa_sq, group);
  cl.xa_sq = group[0], cl.xa_log = group[1], cl.ya = group[2], cl.yb11 = group[3];
  load_lanes_transposed(&c[0]->yb21, &c[1]->yb21, &c[2]->yb21, &c[3]->yb21, group);
  cl.yb21 = group[0], cl.yc11 = group[1], cl.yc22 = group[2], cl.yc12 = group[3];
  const LubricationScalarsOf<Lanes> r =
      lubrication_scalars_at(load_lanes(st.xi + k), load_lanes(st.log_inv_xi + k), cl);
  Vec3Lanes force1, torque1, torque2;
  resistance_law(v.U1, v.U2, v.W1, v.W2, n, r, eta_f, force1, torque1, torque2);
  Vec3 sink;
  Vec3 *f[4], *t1[4], *t2[4];
  for (int s = 0; s < 4; ++s) {
    const bool real = Full || k + s < count;
    f[s] = real ? &st.share[l[s]].force : &sink;
    t1[s] = real ? &st.torque1[l[s]] : &sink;
    t2[s] = real ? &st.share[l[s]].torque2 : &sink;
  }
  store_lanes(force1, f[0], f[1], f[2], f[3]);
  if (Keep) {  // (the stress's copy, st.lubrication_force not null)
    Vec3* fl[4];
    for (int s = 0; s < 4; ++s) fl[s] = Full || k + s < count ? &st.lubrication_force[l[s]] : &sink;
    store_lanes(force1, fl[0], fl[1], fl[2], fl[3]);
  }
  store_lanes(torque1, t1[0], t1[1], t1[2], t1[3]);
  store_lanes(torque2, t2[0], t2[1], t2[2], t2[3]);
}

// The law of lubricate_pairs for all `count` pairs in lanes, with its results to rounding
// (the lanes fuse multiply-adds, the generic build's scalar code does not: every pair goes
// through the lanes whatever its place in the batch, so the results do not depend on how
// the pairs fall into batches, i.e. on the thread count).
[[gnu::target("avx2,fma")]] void lubricate_pairs_in_lanes(const LubricationStage& stage, int count) {
  const LubricationStage st = stage;
  const Lanes eta_f = broadcast_lanes(st.eta_f);
  int k = 0;
  if (st.lubrication_force != nullptr) {
    for (; k + 4 <= count; k += 4) lubricate_group<true, true>(st, k, count, eta_f);
    if (k < count) lubricate_group<false, true>(st, k, count, eta_f);
  } else {
    for (; k + 4 <= count; k += 4) lubricate_group<true, false>(st, k, count, eta_f);
    if (k < count) lubricate_group<false, false>(st, k, count, eta_f);
  }
}

// What the contact law reads and writes for a batch's touching pairs k (in the order of
// `touching`): pair l = touching[k] of the batch.
struct ContactStage {
  ParticleView p;
  const int* owner;
  const int* partner;  // of the batch's pairs: partner[l], and so the arrays below
  const int* image_code;
  const Vec3* velocity_shift_of;
  const int* touching;
  const double *nx, *ny, *nz, *overlap;
  const double *a1, *a2;  // the lanes' copies of the radii (touch_pairs reads p.a)
  double dt;
  ContactParams contact;
  PairShare* share;
  Vec3* torque1;
  Vec3* spring;
  std::uint8_t* touching_flag;
  std::uint8_t* sliding_flag;
  Vec3* contact_force;  // the history's (null: not kept)
};

// A stage's pointers into the list's per-pair arrays moved to the batch that starts at pair
// q0 (the geometry and contact stages share these six; contact_force may be null).
template <class Stage>
void point_at_batch(Stage& st, const int* partner, PairShare* share, Vec3* spring, std::uint8_t* touching_flag,
                    std::uint8_t* sliding_flag, Vec3* contact_force, int q0) {
  st.partner = partner + q0;
  st.share = share + q0;
  st.spring = spring + q0;
  st.touching_flag = touching_flag + q0;
  st.sliding_flag = sliding_flag + q0;
  st.contact_force = contact_force != nullptr ? contact_force + q0 : nullptr;
}

// The law for touching pairs [begin, end), one after another; returns the largest of
// `worst` and their overlaps over the smaller radius.
[[gnu::always_inline]] inline double touch_pairs(const ContactStage& st, int begin, int end, double worst) {
  for (int k = begin; k < end; ++k) {
    const int l = st.touching[k];
    const PairKinematics kin =
        kinematics(st.p, st.owner[l], st.partner[l], st.velocity_shift_of[st.image_code[l]]);
    const double delta = st.overlap[k];
    const ContactResult cr =
        contact_force(kin, Vec3{st.nx[k], st.ny[k], st.nz[k]}, delta, st.spring[l], st.dt, st.contact);
    st.share[l].force += cr.force.force1;
    if (st.contact_force != nullptr) st.contact_force[l] = cr.force.force1;
    st.torque1[l] += cr.force.torque1;
    st.share[l].torque2 += cr.force.torque2;
    st.spring[l] = cr.spring;
    st.sliding_flag[l] = cr.sliding ? 1 : 0;
    st.touching_flag[l] = 1;
    // The division only for a contact that may beat the largest overlap so far (the
    // test's slack keeps every contact whose rounded ratio could: same result as always).
    const double a_min = std::min(kin.a1, kin.a2);
    if (delta >= worst * a_min * (1.0 - 1e-12)) worst = std::max(worst, delta / a_min);
  }
  return worst;
}

// Touching pairs k..k+3 in AVX lanes; the last group of a batch (not Full) has lanes past
// `count`, which repeat pair count - 1, write to a sink and do not count for the overlap.
// The spring's update (pass 1) and the forces (pass 2) in two passes over the batch.
template <bool Full>
[[gnu::target("avx2,fma"), gnu::always_inline]] inline void touching_lanes(const ContactStage& st, int k, int count,
                                                                           int l[4], int i[4], int j[4]) {
  for (int s = 0; s < 4; ++s) {
    l[s] = st.touching[Full ? k + s : std::min(k + s, count - 1)];
    i[s] = st.owner[l[s]];
    j[s] = st.partner[l[s]];
  }
}

[[gnu::target("avx2,fma"), gnu::always_inline]] inline Vec3Lanes slip_of_group(const ContactStage& st, int k,
                                                                               const int l[4], const int i[4],
                                                                               const int j[4]) {
  const VelocitiesLanes v = velocities_in_lanes(st.p, st.velocity_shift_of, st.image_code, l, i, j);
  const Vec3Lanes n{load_lanes(st.nx + k), load_lanes(st.ny + k), load_lanes(st.nz + k)};
  return contact_slip(v.U1, v.U2, v.W1, v.W2, load_lanes(st.a1 + k), load_lanes(st.a2 + k), n);
}

template <bool Full>
[[gnu::target("avx2,fma"), gnu::always_inline]] inline void spring_group(const ContactStage& st, int k, int count) {
  int l[4], i[4], j[4];
  touching_lanes<Full>(st, k, count, l, i, j);
  const Vec3Lanes n{load_lanes(st.nx + k), load_lanes(st.ny + k), load_lanes(st.nz + k)};
  LanesMask sliding;
  const Vec3Lanes u =
      contact_spring(slip_of_group(st, k, l, i, j), n, load_lanes(st.overlap + k),
                     load_lanes(&st.spring[l[0]], &st.spring[l[1]], &st.spring[l[2]], &st.spring[l[3]]), st.dt,
                     st.contact, sliding);
  Vec3 sink;
  Vec3* spring[4];
  for (int s = 0; s < 4; ++s) spring[s] = Full || k + s < count ? &st.spring[l[s]] : &sink;
  store_lanes(u, spring[0], spring[1], spring[2], spring[3]);
  const int slides = lane_bits(sliding);
  const int real_lanes = Full ? 4 : count - k;
  for (int s = 0; s < real_lanes; ++s) st.sliding_flag[l[s]] = std::uint8_t((slides >> s) & 1);
}

template <bool Full>
[[gnu::target("avx2,fma"), gnu::always_inline]] inline void force_group(const ContactStage& st, int k, int count,
                                                                        Lanes& worst_lanes) {
  int l[4], i[4], j[4];
  touching_lanes<Full>(st, k, count, l, i, j);
  const Vec3Lanes n{load_lanes(st.nx + k), load_lanes(st.ny + k), load_lanes(st.nz + k)};
  const Lanes a1 = load_lanes(st.a1 + k), a2 = load_lanes(st.a2 + k);
  const Lanes delta = load_lanes(st.overlap + k);
  const Vec3Lanes slip = st.contact.has_dashpots() ? slip_of_group(st, k, l, i, j) : Vec3Lanes{};
  Vec3Lanes force1, torque1, torque2;
  contact_forces(slip, n, delta, load_lanes(&st.spring[l[0]], &st.spring[l[1]], &st.spring[l[2]], &st.spring[l[3]]),
                 a1, a2, st.contact, force1, torque1, torque2);
  Vec3 sink[2];
  Vec3 *f[4], *t1[4], *t2[4];
  for (int s = 0; s < 4; ++s) {
    const bool real = Full || k + s < count;
    f[s] = real ? &st.share[l[s]].force : &sink[0];
    t1[s] = real ? &st.torque1[l[s]] : &sink[1];
    t2[s] = real ? &st.share[l[s]].torque2 : &sink[1];
  }
  if (st.contact_force != nullptr) {
    Vec3* fc[4];
    for (int s = 0; s < 4; ++s) fc[s] = Full || k + s < count ? &st.contact_force[l[s]] : &sink[0];
    store_lanes(force1, fc[0], fc[1], fc[2], fc[3]);
  }
  store_lanes(load_lanes(f[0], f[1], f[2], f[3]) + force1, f[0], f[1], f[2], f[3]);
  store_lanes(load_lanes(t1[0], t1[1], t1[2], t1[3]) + torque1, t1[0], t1[1], t1[2], t1[3]);
  store_lanes(load_lanes(t2[0], t2[1], t2[2], t2[3]) + torque2, t2[0], t2[1], t2[2], t2[3]);
  // (the geometry stage has set the touching flags)
  const int real_lanes = Full ? 4 : count - k;
  const Lanes a_min = a2 < a1 ? a2 : a1;  // std::min(a1, a2)
  // As in touch_pairs, the division only where a lane may beat the largest so far.
  const int may = lane_bits(delta >= worst_lanes * a_min * (1.0 - 1e-12)) & ((1 << real_lanes) - 1);
  if (may != 0) {
    const Lanes ratio = delta / a_min;
    const LanesMask real = Full ? LanesMask{} == LanesMask{} : Lanes{0.0, 1.0, 2.0, 3.0} < double(count - k);
    worst_lanes = real & (worst_lanes < ratio) ? ratio : worst_lanes;  // std::max
  }
}

// The law of touch_pairs for all `count` pairs in lanes, with its results to rounding
// (see lubricate_pairs_in_lanes); returns the largest of `worst` and their overlaps over
// the smaller radius.
[[gnu::target("avx2,fma")]] double touch_pairs_in_lanes(const ContactStage& stage, int count, double worst) {
  const ContactStage st = stage;
  Lanes worst_lanes = broadcast_lanes(worst);
  int k = 0;
  for (; k + 4 <= count; k += 4) spring_group<true>(st, k, count);
  if (k < count) spring_group<false>(st, k, count);
  for (k = 0; k + 4 <= count; k += 4) force_group<true>(st, k, count, worst_lanes);
  if (k < count) force_group<false>(st, k, count, worst_lanes);
  for (int s = 0; s < 4; ++s) worst = std::max(worst, worst_lanes[s]);
  return worst;
}

// ln(1/xi) of xi[0, count), four at a time (the arrays have room for a last four).
[[gnu::target("avx2,fma")]] void logarithms_in_lanes(const double* xi, double* log_inv_xi, int count) {
  for (int k = 0; k < count; k += 4) store_lanes(log_inv_xi + k, -natural_log(load_lanes(xi + k)));
}

// Adds to f and t what particle i receives as the second particle of its pairs, in pair
// order, asking kGatherPrefetchAhead entries ahead for the shares (scattered, and out of
// cache at large N).
[[gnu::always_inline]] inline void add_second_shares(const PairShare* share, const int* rev_first, const int* rev_pair,
                                                     int i, Vec3& f, Vec3& t, int pairs_total) {
  const int end = rev_first[i + 1];
  for (int m = rev_first[i]; m < end; ++m) {
    if (m + kGatherPrefetchAhead < pairs_total) {
      const int qf = rev_pair[m + kGatherPrefetchAhead];
      __builtin_prefetch(&share[qf]);
      __builtin_prefetch(reinterpret_cast<const char*>(&share[qf]) + sizeof(PairShare) - 1);
    }
    const PairShare& sh = share[rev_pair[m]];
    f -= sh.force;
    t += sh.torque2;
  }
}

// bad, or i if it is smaller and f or t is not finite.
[[gnu::always_inline]] inline int finite_or(int bad, int i, const Vec3& f, const Vec3& t) {
  const bool finite = std::isfinite(f.x) && std::isfinite(f.y) && std::isfinite(f.z) && std::isfinite(t.x) &&
                      std::isfinite(t.y) && std::isfinite(t.z);
  return finite ? bad : std::min(bad, i);
}

// What the laws with a history of their own (pair_laws.hpp, HistoryLaw) read and write for a
// batch's touching pairs k (in the order of `touching`): pair l = touching[k] of the batch.
struct HistoryStage {
  ParticleView p;
  const int* owner;
  const int* partner;  // of the batch's pairs: partner[l], and so share, touching_flag
  const int* image_code;
  const Vec3* velocity_shift_of;
  const int* touching;
  int count;
  const double *nx, *ny, *nz, *overlap;
  double dt;
  ContactParams contact;
  PairShare* share;
  Vec3* torque1;
  const std::uint8_t* touching_flag;
  int pairs;  // in the batch
  const HistoryLaw* const* laws;
  int law_count;
  Vec3* const* state;  // each law's states, of the list's pairs from pair 0
  int q0;              // the batch's first pair in the list
};

// Each law on every touching pair, added to the pair's share after the contact springs, and
// the states of the batch's pairs that do not touch forgotten. Out of line: the paper's
// model has no such law, and the pair loop's own code is the same without them.
[[gnu::noinline]] void history_laws_stage(const HistoryStage& st) {
  for (int c = 0; c < st.law_count; ++c) {
    Vec3* const state = st.state[c] + st.q0;
    for (int k = 0; k < st.count; ++k) {
      const int l = st.touching[k];
      const PairKinematics kin = kinematics(st.p, st.owner[l], st.partner[l], st.velocity_shift_of[st.image_code[l]]);
      const PairForce f =
          st.laws[c]->evaluate(state[l], kin, Vec3{st.nx[k], st.ny[k], st.nz[k]}, st.overlap[k], st.dt, st.contact);
      st.share[l].force += f.force1;
      st.torque1[l] += f.torque1;
      st.share[l].torque2 += f.torque2;
    }
    for (int l = 0; l < st.pairs; ++l)
      if (st.touching_flag[l] == 0) state[l] = Vec3{};
  }
}

}  // namespace

ForceReport compute_forces(const Box& box, const ImposedFlow& flow, const PairList& list,
                           const InteractionSettings& s, double dt, Particles& p,
                           ContactHistory& history, PairBuffers& buf) {
  const int n = int(p.size());
  const int npairs = list.size();
  if (int(buf.pair.size()) != npairs || int(buf.lubrication_force.size()) != npairs) buf.resize(npairs);
  if (int(history.spring.size()) != npairs) history.resize(npairs);
  // Contact forces are kept per pair only where the stress cannot recompute them from the
  // springs (dashpots: they depend on the velocities of the evaluation).
  const bool keep_contact_forces = s.contacts && s.contact.has_dashpots();
  if (keep_contact_forces && int(history.force.size()) != npairs) history.force.assign(npairs, Vec3{});
  // The laws with a history of their own (the rolling spring) keep it only where they act.
  const std::vector<const HistoryLaw*> history_laws = history_laws_in_use(s.contacts, s.contact);
  for (const HistoryLaw* law : history_laws)
    if (int(history.of(law->state).size()) != npairs) history.of(law->state).assign(npairs, Vec3{});
  const bool tabulated = classify_radii(p, buf);
  // Position and imposed-velocity offsets of the 27 neighbouring images.
  std::array<Vec3, 27> shift, velocity_shift;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c) {
        const Image m{a, b, c};
        const int code = PairImage(m).code();
        shift[code] = box.shift(m);
        velocity_shift[code] = flow.gradient * shift[code];
      }
  const int threads = omp_get_max_threads();
  if (int(buf.thread_weight.size()) != threads) {
    buf.thread_weight.assign(threads, 1.0);
    buf.thread_seconds.assign(threads, 0.0);
  }
  const double h_reach = reach_beyond_contact(s);
  const std::vector<const CentralLaw*> central = central_laws_in_use(s);
  std::vector<double> central_ranges;
  double central_reach_all = 0.0;
  for (const CentralLaw* law : central) {
    central_ranges.push_back(law->range(s));
    central_reach_all = std::max(central_reach_all, central_ranges.back());
  }
  double max_overlap = 0.0;
  int first_bad = n;

  in_parallel([&] {
    // Everything the loops read is copied into locals of this (outlined) region: they
    // store bytes (the contact flags), which may alias any object, so data pointers held in
    // the vectors, settings, and the region's shared variables (reached through pointers)
    // would otherwise be loaded again after every such store.
    const ParticleView pv{p.position.data(), p.radius.data(), p.velocity.data(), p.angular_velocity.data()};
    Vec3* const force = p.force.data();
    Vec3* const torque = p.torque.data();
    const int* const first = list.first.data();
    const int* const partner = list.partner.data();
    const PairImage* const image = list.image.data();
    PairShare* const share = buf.pair.data();
    Vec3* const lubrication_force = buf.keep_lubrication_forces ? buf.lubrication_force.data() : nullptr;
    Vec3* const spring = history.spring.data();
    std::uint8_t* const touching_flag = history.touching.data();
    std::uint8_t* const sliding_flag = history.sliding.data();
    Vec3* const contact_force = keep_contact_forces ? history.force.data() : nullptr;
    const HistoryLaw* const* const history_law = history_laws.data();
    const int history_count = int(history_laws.size());
    std::array<Vec3*, kPairStateSlots> law_state{};  // each history law's states, from pair 0
    for (int k = 0; k < history_count; ++k) law_state[std::size_t(k)] = history.of(history_law[k]->state).data();
    const std::uint8_t* const radius_class = buf.radius_class.data();
    const double* const class_radius = buf.radii.data();
    const LubricationTable::View table = buf.table.view();
    const Vec3* const shift_of = shift.data();
    const Vec3* const velocity_shift_of = velocity_shift.data();
    const LubricationParams lub = s.lub;
    const ContactParams contact = s.contact;
    const bool lubrication = s.lubrication, contacts = s.contacts, by_table = tabulated;
    const InteractionSettings& settings = s;
    const CentralLaw* const* const central_law = central.data();
    const double* const central_range = central_ranges.data();
    const int central_count = int(central.size());
    const double central_reach = central_reach_all;
    const double reach_beyond_contact = h_reach, eta_f = s.eta_f, step = dt;
    const int pairs_total = npairs;
    const bool prefetch_pair_arrays = npairs >= kPrefetchPairArraysFrom;
    const bool in_lanes = s.simd_lanes && cpu_has_avx2() && cpu_has_fma();
    const Mat3 gradient = flow.gradient;
    const Vec3 x0 = flow.stagnation_point, flow_rotation = flow.angular_velocity;
    double worst = 0.0;  // largest overlap ratio of this thread's contacts
    const int* const rev_first = list.rev_first.data();
    const int* const rev_pair = list.rev_pair.data();
    int bad = n;  // first particle of this thread's with a non-finite force or torque

    const ParticleRange range = balanced_share(n, first, buf.thread_weight.data());
    const double started = omp_get_wtime();
    PairBatch& batch = thread_batch();
    // Room for the largest batch (kBatchPairs, or one particle's pairs where they are
    // more: the list keeps the most any particle owns, which a pass over the particles
    // here would cost every step), so the batch's arrays stay where they are and the
    // stages are built once: each batch moves only their pointers into the list's per-pair
    // arrays.
    batch.reserve(std::max(kBatchPairs, list.most_owned));
    int* const owner = batch.owner.data();
    int* const image_code = batch.image.data();
    Vec3* const r = batch.r.data();
    Vec3* const torque1 = batch.torque1.data();
    double* const d2 = batch.d2.data();
    int* const within_list = batch.within.data();
    int* const lubricated_list = batch.lubricated.data();
    int* const touching_list = batch.touching.data();
    double* const nx = batch.nx.data();
    double* const ny = batch.ny.data();
    double* const nz = batch.nz.data();
    double* const lub_gap = batch.lub_gap.data();
    double* const contact_nx = batch.contact_nx.data();
    double* const contact_ny = batch.contact_ny.data();
    double* const contact_nz = batch.contact_nz.data();
    double* const overlap = batch.overlap.data();
    double* const contact_a1 = batch.contact_a1.data();
    double* const contact_a2 = batch.contact_a2.data();
    const LubricationCoefficients** const coefficients = batch.coefficients.data();
    LubricationCoefficients* const own_coefficients = batch.own_coefficients.data();
    double* const xi = batch.xi.data();
    double* const log_inv_xi = batch.log_inv_xi.data();

    GeometryStage geometry{pv, owner, partner, image, shift_of, reach_beyond_contact, lub.h_cut, lub.h_min,
                           lubrication, contacts, image_code, lubricated_list, nx, ny, nz, xi, touching_list,
                           contact_nx, contact_ny, contact_nz, overlap, contact_a1, contact_a2, torque1, share,
                           touching_flag, spring, sliding_flag, contact_force, batch.pair_nx.data(),
                           batch.pair_ny.data(), batch.pair_nz.data(), batch.pair_gap.data(), batch.pair_xi.data(),
                           batch.pair_a1.data(), batch.pair_a2.data(), batch.group_bits.data(),
                           by_table ? radius_class : nullptr, by_table ? class_radius : nullptr};
    LubricationStage lubrication_stage{pv,       owner,        partner,         image_code, velocity_shift_of,
                                       lubricated_list, nx, ny, nz, xi, log_inv_xi, by_table, table, radius_class,
                                       coefficients, lub.eta_f, share, torque1, lubrication_force};
    ContactStage contact_stage{pv,         owner,         partner,    image_code,   velocity_shift_of,
                               touching_list, contact_nx, contact_ny, contact_nz, overlap,
                               contact_a1, contact_a2,    step,       contact,      share,
                               torque1,    spring,        touching_flag, sliding_flag, contact_force};
    for (int i0 = range.begin; i0 < range.end;) {
      // A batch: the next particles whose own pairs together fit kBatchPairs (at least one).
      int i1 = i0 + 1;
      while (i1 < range.end && first[i1 + 1] - first[i0] <= kBatchPairs) ++i1;
      const int q0 = first[i0];
      const int m = first[i1] - q0;
      int lubricated = 0, touching = 0, in_central = 0;
      if (prefetch_pair_arrays) {
        // The per-pair arrays' stretch kPairArraysAhead pairs on (batches hold at most
        // kBatchPairs pairs, so the stretches of consecutive batches leave no gap).
        const int qa = std::min(pairs_total, q0 + m + kPairArraysAhead - kBatchPairs);
        const int qb = std::min(pairs_total, q0 + m + kPairArraysAhead);
        if (qa < qb) {
          prefetch_lines<true>(share + qa, share + qb);
          prefetch_lines<true>(spring + qa, spring + qb);
          prefetch_lines<true>(touching_flag + qa, touching_flag + qb);
          prefetch_lines<true>(sliding_flag + qa, sliding_flag + qb);
          prefetch_lines<false>(image + qa, image + qb);
          prefetch_lines<false>(partner + qa, partner + qb);
        }
      }
      if (in_lanes) {
        // 1 and 2 together, four pairs at a time, after the owner of each pair is noted.
        for (int q = q0; q < q0 + m; ++q) prefetch_partner_ahead(pv, partner, q, pairs_total);
        note_owners(first, i0, i1, owner);
        point_at_batch(geometry, partner, share, spring, touching_flag, sliding_flag, contact_force, q0);
        geometry.image = image + q0;
        geometry_in_lanes(geometry, m, lubricated, touching);
        if (central_count > 0) {
          const double* const gap = batch.pair_gap.data();
          for (int l = 0; l < m; ++l) {
            batch.central[in_central] = l;
            batch.central_nx[in_central] = batch.pair_nx[l];
            batch.central_ny[in_central] = batch.pair_ny[l];
            batch.central_nz[in_central] = batch.pair_nz[l];
            batch.central_gap[in_central] = gap[l];
            in_central += gap[l] <= central_reach ? 1 : 0;
          }
        }
      } else {
        // 1. Separation of every pair; those within reach are listed in `within_list`.
        int within = 0;
        for (int i = i0; i < i1; ++i) {
          const Vec3 x_i = pv.x[i];
          const double a_i = pv.a[i];
          for (int q = first[i]; q < first[i + 1]; ++q) {
            prefetch_partner_ahead(pv, partner, q, pairs_total);
            const int l = q - q0;
            const int j = partner[q];
            const int code = image[q].code();
            const Vec3 rl = x_i - (pv.x[j] + shift_of[code]);
            const double reach = (a_i + pv.a[j]) + reach_beyond_contact;
            const double d2l = norm2(rl);
            owner[l] = i;
            image_code[l] = code;
            r[l] = rl;
            d2[l] = d2l;
            torque1[l] = Vec3{};
            share[q] = PairShare{};
            touching_flag[q] = 0;
            within_list[within] = l;
            within += d2l <= reach * reach ? 1 : 0;
          }
        }
        // 2. Distance, normal and gap of the pairs within reach; lubricated, touching and
        // central-law ones listed.
        int* const central_list = batch.central.data();
        double* const central_nx = batch.central_nx.data();
        double* const central_ny = batch.central_ny.data();
        double* const central_nz = batch.central_nz.data();
        double* const central_gap = batch.central_gap.data();
        for (int k = 0; k < within; ++k) {
          const int l = within_list[k];
          const double dist = std::sqrt(d2[l]);
          const Vec3 nl = r[l] / dist;
          const double g = dist - (pv.a[owner[l]] + pv.a[partner[q0 + l]]);
          lubricated_list[lubricated] = l;
          nx[lubricated] = nl.x;
          ny[lubricated] = nl.y;
          nz[lubricated] = nl.z;
          lub_gap[lubricated] = g;
          lubricated += lubrication && lubrication_acts(g, lub) ? 1 : 0;
          touching_list[touching] = l;
          contact_nx[touching] = nl.x;
          contact_ny[touching] = nl.y;
          contact_nz[touching] = nl.z;
          overlap[touching] = -g;
          touching += contacts && g < 0.0 ? 1 : 0;
          if (central_count > 0) {  // (optional laws: nothing stored for the paper's model)
            central_list[in_central] = l;
            central_nx[in_central] = nl.x;
            central_ny[in_central] = nl.y;
            central_nz[in_central] = nl.z;
            central_gap[in_central] = g;
            in_central += g <= central_reach ? 1 : 0;
          }
        }
      }

      // 3. Lubrication.
      if (lubricated > 0) {
        if (!by_table)
          for (int k = 0; k < lubricated; ++k) {
            const int l = lubricated_list[k];
            own_coefficients[k] = lubrication_coefficients(pv.a[owner[l]], pv.a[partner[q0 + l]]);
            coefficients[k] = &own_coefficients[k];
          }
        if (!in_lanes)  // (the lanes' geometry stage has computed xi)
          for (int k = 0; k < lubricated; ++k) {
            const int l = lubricated_list[k];
            const LubricationCoefficients& c =
                by_table ? table(radius_class[owner[l]], radius_class[partner[q0 + l]]) : *coefficients[k];
            xi[k] = lubrication_xi(lub_gap[k], c, lub);
          }
        if (in_lanes) logarithms_in_lanes(xi, log_inv_xi, lubricated);
        else
          for (int k = 0; k < lubricated; ++k) log_inv_xi[k] = -natural_log(xi[k]);
        lubrication_stage.partner = partner + q0;
        lubrication_stage.share = share + q0;
        lubrication_stage.lubrication_force = lubrication_force != nullptr ? lubrication_force + q0 : nullptr;
        if (in_lanes) lubricate_pairs_in_lanes(lubrication_stage, lubricated);
        else lubricate_pairs(lubrication_stage, 0, lubricated);
      }

      // 4. Contacts.
      if (touching > 0) {
        point_at_batch(contact_stage, partner, share, spring, touching_flag, sliding_flag, contact_force, q0);
        worst = in_lanes ? touch_pairs_in_lanes(contact_stage, touching, worst)
                         : touch_pairs(contact_stage, 0, touching, worst);
      }
      // 4a. The laws with a history of their own (pair_laws.hpp: rolling resistance).
      if (history_count > 0)
        history_laws_stage(HistoryStage{pv, owner, partner + q0, image_code, velocity_shift_of, touching_list,
                                        touching, contact_nx, contact_ny, contact_nz, overlap, step, contact,
                                        share + q0, torque1, touching_flag + q0, m, history_law, history_count,
                                        law_state.data(), q0});
      // 4b. The central laws (pair_laws.hpp: the repulsion), each on the listed pairs in its
      // range, added to the pair's share after the other laws.
      for (int c = 0; c < central_count; ++c)
        for (int k = 0; k < in_central; ++k) {
          const double g = batch.central_gap[k];
          if (!(g <= central_range[c])) continue;
          const int l = batch.central[k];
          share[q0 + l].force += central_law[c]->magnitude(g, settings) *
                                 Vec3{batch.central_nx[k], batch.central_ny[k], batch.central_nz[k]};
        }
      // An open contact forgets its spring and kept force (with lanes the geometry stage has
      // done it). The spring is written for every pair, as a select: whether a pair touches
      // is a coin toss to the branch predictor.
      if (!in_lanes)
        for (int q = q0; q < q0 + m; ++q) {
          const bool keep = touching_flag[q] != 0;
          const Vec3 u = spring[q];
          spring[q] = Vec3{keep ? u.x : 0.0, keep ? u.y : 0.0, keep ? u.z : 0.0};
          if (contact_force != nullptr && !keep) contact_force[q] = Vec3{};
          sliding_flag[q] = keep ? sliding_flag[q] : std::uint8_t(0);
        }

      // 5. Each particle's drag plus its share of its own pairs, in pair order (the radius
      // through its class, as in the geometry stage: one stream fewer).
      for (int i = i0; i < i1; ++i) {
        const double a_i = by_table ? class_radius[radius_class[i]] : pv.a[i];
        const DragResult drag = stokes_drag(a_i, eta_f, pv.U[i], pv.W[i], gradient * (pv.x[i] - x0), flow_rotation);
        Vec3 force_i = drag.force, torque_i = drag.torque;
        for (int q = first[i]; q < first[i + 1]; ++q) {
          force_i += share[q].force;
          torque_i += torque1[q - q0];
        }
        force[i] = force_i;
        torque[i] = torque_i;
      }
      i0 = i1;
    }
    buf.thread_seconds[omp_get_thread_num()] = omp_get_wtime() - started;
    // 6. What each particle receives as the second particle of its pairs, once every
    // thread's pairs are evaluated, in pair order.
#pragma omp barrier
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      Vec3 f = force[i], t = torque[i];
      add_second_shares(share, rev_first, rev_pair, i, f, t, pairs_total);
      force[i] = f;
      torque[i] = t;
      bad = finite_or(bad, i, f, t);
    }
#pragma omp critical(rheodem_force_report)
    {
      max_overlap = std::max(max_overlap, worst);
      first_bad = std::min(first_bad, bad);
    }
  });
  rebalance(buf);
  buf.lubrication_kept = buf.keep_lubrication_forces;

  ForceReport r;
  r.max_overlap = max_overlap;
  r.finite = first_bad == n;
  r.first_bad = r.finite ? -1 : first_bad;
  return r;
}

int largest_overlap_pair(const Box& box, const Particles& p, const PairList& list) {
  int best = -1;
  double best_ratio = 0.0;
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    const double ratio = -g.gap / std::min(g.a1, g.a2);
    if (g.touching() && ratio > best_ratio) {
      best_ratio = ratio;
      best = g.q;
    }
  });
  return best;
}

}  // namespace rheodem
