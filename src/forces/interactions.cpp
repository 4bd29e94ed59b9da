#include "forces/interactions.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <omp.h>

#include "forces/drag.hpp"

namespace rheodem {

void PairBuffers::resize(int pairs) { pair.assign(pairs, PairShare{}); }

namespace {
// Index of radius a in radii; radii.size() if absent.
int radius_class_of(const std::vector<double>& radii, double a) {
  int c = 0;
  while (c < int(radii.size()) && radii[c] != a) ++c;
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
#pragma omp parallel for schedule(static) reduction(&& : all_known)
    for (int i = 0; i < n; ++i) {
      buf.radius_class[i] = radius_class_of(buf.radii, p.radius[i]);
      all_known = all_known && buf.radius_class[i] < known;
    }
    if (all_known) return true;
  }
  bool grown = false;
  for (int i = 0; i < n; ++i) {
    const double a = p.radius[i];
    const int c = radius_class_of(buf.radii, a);
    const int k = int(buf.radii.size());
    if (c == k) {
      if (k == kMaxRadiusClasses) return false;
      buf.radii.push_back(a);
      grown = true;
    }
    buf.radius_class[i] = c;
  }
  if (grown) buf.table = LubricationTable(buf.radii);
  return true;
}

constexpr int kPrefetchAhead = 8;  // pairs
// The second particles' pass does little per pair: it must ask further ahead for its
// scattered reads to arrive in time (8 cost 7 % at N = 50,000 against 32).
constexpr int kGatherPrefetchAhead = 32;

// The pair loop runs over batches of consecutive particles with at most this many own
// pairs together, in stages (separations, then distances, logarithms, the lubrication law,
// the contact law), each a loop over the batch's pairs with no dependence between
// iterations: a pair's law is a long chain of dependent operations (square roots, a log,
// divisions), and one pair after another left the processor waiting on each chain.
constexpr int kBatchPairs = 64;

// Workspace of one batch, indexed by the pair's position in the batch (l = q - q0) or,
// for the lubrication stage, by its position k in the list of pairs within reach.
struct PairBatch {
  std::vector<int> owner;  // i of each pair
  std::vector<int> image;  // image_code of each pair's image of j
  std::vector<Vec3> r, normal, torque1;
  std::vector<double> d2, gap;
  std::vector<int> within, touching;  // pairs within reach / in contact
  std::vector<const LubricationCoefficients*> coefficients;
  std::vector<LubricationCoefficients> own_coefficients;  // untabulated radii
  std::vector<double> xi, log_inv_xi;

  void reserve(int m) {
    if (int(owner.size()) >= m) return;
    for (auto* v : {&owner, &image, &within, &touching}) v->resize(m);
    for (auto* v : {&r, &normal, &torque1}) v->resize(m);
    for (auto* v : {&d2, &gap, &xi, &log_inv_xi}) v->resize(m);
    coefficients.resize(m);
    own_coefficients.resize(m);
  }
};

// One per thread, kept between calls (no allocation in the time loop once grown).
PairBatch& thread_batch() {
  thread_local PairBatch batch;
  return batch;
}

// The contiguous share of [0, n) that OpenMP's static schedule gives the calling thread
// (the first n % T threads get one more), so this loop and every `schedule(static)` loop
// over the particles touch the same particles on the same thread.
struct ParticleRange {
  int begin, end;
};
ParticleRange static_share(int n) {
  const int threads = omp_get_num_threads(), t = omp_get_thread_num();
  const int q = n / threads, extra = n % threads;
  const int begin = t * q + std::min(t, extra);
  return {begin, begin + q + (t < extra ? 1 : 0)};
}

inline PairKinematics kinematics(const Particles& p, int i, int j, const Vec3& velocity_shift, const Vec3& r) {
  PairKinematics k;
  k.r = r;
  k.a1 = p.radius[i];
  k.a2 = p.radius[j];
  k.U1 = p.velocity[i];
  k.U2 = p.velocity[j] + velocity_shift;
  k.W1 = p.angular_velocity[i];
  k.W2 = p.angular_velocity[j];
  return k;
}

}  // namespace

ForceReport compute_forces(const Box& box, const ImposedFlow& flow, const PairList& list,
                           const InteractionSettings& s, double dt, Particles& p,
                           ContactHistory& history, PairBuffers& buf) {
  const int n = int(p.size());
  const int npairs = list.size();
  if (int(buf.pair.size()) != npairs) buf.resize(npairs);
  if (int(history.spring.size()) != npairs) history.resize(npairs);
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
  const double h_reach = s.lubrication ? s.lub.h_cut : 0.0;
  double max_overlap = 0.0;

#pragma omp parallel reduction(max : max_overlap)
  {
    const ParticleRange range = static_share(n);
    PairBatch& batch = thread_batch();
    for (int i0 = range.begin; i0 < range.end;) {
      // A batch: the next particles whose own pairs together fit kBatchPairs (at least one).
      int i1 = i0 + 1;
      while (i1 < range.end && list.first[i1 + 1] - list.first[i0] <= kBatchPairs) ++i1;
      const int q0 = list.first[i0];
      const int m = list.first[i1] - q0;
      batch.reserve(m);

      // 1. Separation of every pair; those within reach are listed in `within`.
      int within = 0;
      for (int i = i0; i < i1; ++i) {
        const Vec3 xi = p.position[i];
        const double ai = p.radius[i];
        for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
          // Ask for the data of a pair a few pairs ahead: partners owned by the other thread
          // (or out of cache at large N) cost hundreds of ns if the loads wait until needed.
          if (q + kPrefetchAhead < npairs) {
            const int jf = list.partner[q + kPrefetchAhead];
            __builtin_prefetch(&p.position[jf]);
            __builtin_prefetch(&p.velocity[jf]);
            __builtin_prefetch(&p.angular_velocity[jf]);
          }
          const int l = q - q0;
          const int j = list.partner[q];
          const int code = list.image[q].code();
          const Vec3 r = xi - (p.position[j] + shift[code]);
          const double reach = (ai + p.radius[j]) + h_reach;
          const double d2 = norm2(r);
          batch.owner[l] = i;
          batch.image[l] = code;
          batch.r[l] = r;
          batch.d2[l] = d2;
          batch.torque1[l] = Vec3{};
          buf.pair[q] = PairShare{};
          history.touching[q] = 0;
          batch.within[within] = l;
          within += d2 <= reach * reach ? 1 : 0;
        }
      }

      // 2. Distance, normal and gap of the pairs within reach; touching ones listed.
      int touching = 0;
      for (int k = 0; k < within; ++k) {
        const int l = batch.within[k];
        const double dist = std::sqrt(batch.d2[l]);
        batch.normal[l] = batch.r[l] / dist;
        const double gap = dist - (p.radius[batch.owner[l]] + p.radius[list.partner[q0 + l]]);
        batch.gap[l] = gap;
        batch.touching[touching] = l;
        touching += s.contacts && gap < 0.0 ? 1 : 0;
      }

      // 3. Lubrication: the logarithms in a row, then the pair law.
      if (s.lubrication) {
        for (int k = 0; k < within; ++k) {
          const int l = batch.within[k];
          const int i = batch.owner[l], j = list.partner[q0 + l];
          if (tabulated) {
            batch.coefficients[k] = &buf.table(buf.radius_class[i], buf.radius_class[j]);
          } else {
            batch.own_coefficients[k] = lubrication_coefficients(p.radius[i], p.radius[j]);
            batch.coefficients[k] = &batch.own_coefficients[k];
          }
          batch.xi[k] = lubrication_xi(batch.gap[l], *batch.coefficients[k], s.lub);
        }
        for (int k = 0; k < within; ++k) batch.log_inv_xi[k] = -std::log(batch.xi[k]);
        for (int k = 0; k < within; ++k) {
          const int l = batch.within[k];
          if (!lubrication_acts(batch.gap[l], s.lub)) continue;
          const int q = q0 + l;
          const PairKinematics kin =
              kinematics(p, batch.owner[l], list.partner[q], velocity_shift[batch.image[l]], batch.r[l]);
          const PairForce lf = pair_resistance_force(
              kin, batch.normal[l], lubrication_scalars_at(batch.xi[k], batch.log_inv_xi[k], *batch.coefficients[k]),
              s.lub.eta_f);
          buf.pair[q].lubrication_force = lf.force1;
          batch.torque1[l] = lf.torque1;
          buf.pair[q].torque2 = lf.torque2;
        }
      }

      // 4. Contacts.
      for (int k = 0; k < touching; ++k) {
        const int l = batch.touching[k];
        const int q = q0 + l;
        const int i = batch.owner[l], j = list.partner[q];
        const PairKinematics kin = kinematics(p, i, j, velocity_shift[batch.image[l]], batch.r[l]);
        const double delta = -batch.gap[l];
        const ContactResult cr = contact_force(kin, batch.normal[l], delta, history.spring[q], dt, s.contact);
        buf.pair[q].contact_force = cr.force.force1;
        batch.torque1[l] += cr.force.torque1;
        buf.pair[q].torque2 += cr.force.torque2;
        history.spring[q] = cr.spring;
        history.sliding[q] = cr.sliding ? 1 : 0;
        history.touching[q] = 1;
        // The division only for a contact that may beat the largest overlap so far (the
        // test's slack keeps every contact whose rounded ratio could: same result as always).
        const double a_min = std::min(kin.a1, kin.a2);
        if (delta >= max_overlap * a_min * (1.0 - 1e-12)) max_overlap = std::max(max_overlap, delta / a_min);
      }
      for (int q = q0; q < q0 + m; ++q)
        if (!history.touching[q]) {  // an open contact forgets its spring
          history.spring[q] = Vec3{};
          history.sliding[q] = 0;
        }

      // 5. Each particle's drag plus its share of its own pairs, in pair order.
      for (int i = i0; i < i1; ++i) {
        const DragResult drag = stokes_drag(p.radius[i], s.eta_f, p.velocity[i], p.angular_velocity[i],
                                            flow.velocity(p.position[i]), flow.angular_velocity);
        Vec3 force_i = drag.force, torque_i = drag.torque;
        for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
          force_i += buf.pair[q].lubrication_force + buf.pair[q].contact_force;
          torque_i += batch.torque1[q - q0];
        }
        p.force[i] = force_i;
        p.torque[i] = torque_i;
      }
      i0 = i1;
    }
  }

  int first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad)
  for (int i = 0; i < n; ++i) {
    Vec3 f = p.force[i];
    Vec3 t = p.torque[i];
    for (int m = list.rev_first[i]; m < list.rev_first[i + 1]; ++m) {
      if (m + kGatherPrefetchAhead < npairs) {
        const int qf = list.rev_pair[m + kGatherPrefetchAhead];
        __builtin_prefetch(&buf.pair[qf]);
        __builtin_prefetch(reinterpret_cast<const char*>(&buf.pair[qf]) + sizeof(PairShare) - 1);
      }
      const PairShare& share = buf.pair[list.rev_pair[m]];
      f -= share.lubrication_force + share.contact_force;
      t += share.torque2;
    }
    p.force[i] = f;
    p.torque[i] = t;
    if (!(std::isfinite(f.x) && std::isfinite(f.y) && std::isfinite(f.z) && std::isfinite(t.x) &&
          std::isfinite(t.y) && std::isfinite(t.z)))
      first_bad = std::min(first_bad, i);
  }

  ForceReport r;
  r.max_overlap = max_overlap;
  r.finite = first_bad == n;
  r.first_bad = r.finite ? -1 : first_bad;
  return r;
}

int largest_overlap_pair(const Box& box, const Particles& p, const PairList& list) {
  int best = -1;
  double best_ratio = 0.0;
  const int n = int(p.size());
  for (int i = 0; i < n; ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const int j = list.partner[q];
      const Vec3 r = pair_vector(box, p.position, list, i, q);
      const double delta = p.radius[i] + p.radius[j] - norm(r);
      const double ratio = delta / std::min(p.radius[i], p.radius[j]);
      if (delta > 0.0 && ratio > best_ratio) {
        best_ratio = ratio;
        best = q;
      }
    }
  return best;
}

}  // namespace rheodem
