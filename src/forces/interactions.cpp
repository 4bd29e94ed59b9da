#include "forces/interactions.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "forces/drag.hpp"

namespace rheodem {

void PairBuffers::resize(int pairs) {
  lubrication_force.assign(pairs, Vec3{});
  contact_force.assign(pairs, Vec3{});
  torque2.assign(pairs, Vec3{});
}

namespace {
// Assigns each particle the index of its radius in buf.radii, extending the table
// when a new radius appears. Returns false when there are too many distinct radii
// for a table (the pair loop then computes coefficients per pair).
bool classify_radii(const Particles& p, PairBuffers& buf) {
  const int n = int(p.size());
  buf.radius_class.resize(n);
  bool grown = false;
  for (int i = 0; i < n; ++i) {
    const double a = p.radius[i];
    int c = 0;
    const int k = int(buf.radii.size());
    while (c < k && buf.radii[c] != a) ++c;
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

// Index of an image with components in {-1, 0, 1} (all the list produces).
inline int image_code(const Image& m) { return (m[0] + 1) * 9 + (m[1] + 1) * 3 + (m[2] + 1); }
}  // namespace

ForceReport compute_forces(const Box& box, const ImposedFlow& flow, const PairList& list,
                           const InteractionSettings& s, double dt, Particles& p,
                           ContactHistory& history, PairBuffers& buf) {
  const int n = int(p.size());
  const int npairs = list.size();
  if (int(buf.torque2.size()) != npairs) buf.resize(npairs);
  if (int(history.spring.size()) != npairs) history.resize(npairs);
  const bool tabulated = classify_radii(p, buf);
  // Position and imposed-velocity offsets of the 27 neighbouring images.
  std::array<Vec3, 27> shift, velocity_shift;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c) {
        const Image m{a, b, c};
        shift[image_code(m)] = box.shift(m);
        velocity_shift[image_code(m)] = flow.gradient * shift[image_code(m)];
      }
  const double h_reach = s.lubrication ? s.lub.h_cut : 0.0;
  double max_overlap = 0.0;

#pragma omp parallel for schedule(static) reduction(max : max_overlap)
  for (int i = 0; i < n; ++i) {
    const Vec3 xi = p.position[i];
    const double ai = p.radius[i];
    const DragResult drag = stokes_drag(ai, s.eta_f, p.velocity[i], p.angular_velocity[i],
                                        flow.velocity(xi), flow.angular_velocity);
    Vec3 force_i = drag.force, torque_i = drag.torque;
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      // Ask for the data of a pair a few pairs ahead: partners owned by the other thread
      // (or out of cache at large N) cost hundreds of ns if the loads wait until needed.
      if (q + kPrefetchAhead < npairs) {
        const int jf = list.partner[q + kPrefetchAhead];
        __builtin_prefetch(&p.position[jf]);
        __builtin_prefetch(&p.velocity[jf]);
        __builtin_prefetch(&p.angular_velocity[jf]);
      }
      const int j = list.partner[q];
      const int code = image_code(list.image[q]);
      const Vec3 r = xi - (p.position[j] + shift[code]);
      const double aj = p.radius[j];
      const double contact_distance = ai + aj;
      const double reach = contact_distance + h_reach;
      const double d2 = norm2(r);
      Vec3 fl, fc, t1, t2;
      bool touching = false;
      if (d2 <= reach * reach) {
        PairKinematics k;
        k.r = r;
        k.a1 = ai;
        k.a2 = aj;
        k.U1 = p.velocity[i];
        k.U2 = p.velocity[j] + velocity_shift[code];
        k.W1 = p.angular_velocity[i];
        k.W2 = p.angular_velocity[j];
        const double dist = std::sqrt(d2);
        const Vec3 nrm = r / dist;
        const double gap = dist - contact_distance;
        if (s.lubrication) {
          const PairForce lf =
              tabulated ? lubrication_force(k, nrm, gap,
                                            buf.table(buf.radius_class[i], buf.radius_class[j]),
                                            s.lub)
                        : lubrication_force(k, nrm, gap, lubrication_coefficients(ai, aj), s.lub);
          fl = lf.force1;
          t1 = lf.torque1;
          t2 = lf.torque2;
        }
        if (s.contacts && gap < 0.0) {
          const double delta = -gap;
          const ContactResult cr = contact_force(k, nrm, delta, history.spring[q], dt, s.contact);
          fc = cr.force.force1;
          t1 += cr.force.torque1;
          t2 += cr.force.torque2;
          history.spring[q] = cr.spring;
          history.sliding[q] = cr.sliding ? 1 : 0;
          touching = true;
          max_overlap = std::max(max_overlap, delta / std::min(ai, aj));
        }
      }
      history.touching[q] = touching ? 1 : 0;
      if (!touching) {  // an open contact forgets its spring
        history.spring[q] = Vec3{};
        history.sliding[q] = 0;
      }
      buf.lubrication_force[q] = fl;
      buf.contact_force[q] = fc;
      buf.torque2[q] = t2;
      force_i += fl + fc;
      torque_i += t1;
    }
    p.force[i] = force_i;
    p.torque[i] = torque_i;
  }

  int first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad)
  for (int i = 0; i < n; ++i) {
    Vec3 f = p.force[i];
    Vec3 t = p.torque[i];
    for (int m = list.rev_first[i]; m < list.rev_first[i + 1]; ++m) {
      if (m + kPrefetchAhead < npairs) {
        const int qf = list.rev_pair[m + kPrefetchAhead];
        __builtin_prefetch(&buf.lubrication_force[qf]);
        __builtin_prefetch(&buf.contact_force[qf]);
        __builtin_prefetch(&buf.torque2[qf]);
      }
      const int q = list.rev_pair[m];
      f -= buf.lubrication_force[q] + buf.contact_force[q];
      t += buf.torque2[q];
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
