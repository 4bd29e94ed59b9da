#include "forces/interactions.hpp"

#include <algorithm>
#include <cmath>

#include "forces/drag.hpp"

namespace rheodem {

void PairBuffers::resize(int pairs) {
  lubrication_force.assign(pairs, Vec3{});
  contact_force.assign(pairs, Vec3{});
  torque1.assign(pairs, Vec3{});
  torque2.assign(pairs, Vec3{});
}

PairKinematics pair_kinematics(const Box& box, const ImposedFlow& flow, const Particles& p,
                               const PairList& list, int i, int pair) {
  const int j = list.partner[pair];
  const Vec3 shift = box.shift(list.image[pair]);
  PairKinematics k;
  k.r = p.position[i] - (p.position[j] + shift);
  k.a1 = p.radius[i];
  k.a2 = p.radius[j];
  k.U1 = p.velocity[i];
  k.U2 = p.velocity[j] + flow.gradient * shift;
  k.W1 = p.angular_velocity[i];
  k.W2 = p.angular_velocity[j];
  return k;
}

ForceReport compute_forces(const Box& box, const ImposedFlow& flow, const PairList& list,
                           const InteractionSettings& s, double dt, Particles& p,
                           ContactHistory& history, PairBuffers& buf) {
  const int n = int(p.size());
  const int npairs = list.size();
  if (int(buf.torque1.size()) != npairs) buf.resize(npairs);
  if (int(history.spring.size()) != npairs) history.resize(npairs);
  double max_overlap = 0.0;

#pragma omp parallel for schedule(dynamic, 64) reduction(max : max_overlap)
  for (int i = 0; i < n; ++i) {
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const PairKinematics k = pair_kinematics(box, flow, p, list, i, q);
      const double contact_distance = k.a1 + k.a2;
      const double reach = contact_distance + s.lub.h_cut;
      const double d2 = norm2(k.r);
      Vec3 fl, fc, t1, t2;
      bool touching = false;
      if (d2 <= reach * reach) {
        if (s.lubrication) {
          const PairForce lf = lubrication_force(k, s.lub);
          fl = lf.force1;
          t1 = lf.torque1;
          t2 = lf.torque2;
        }
        const double delta = contact_distance - std::sqrt(d2);
        if (s.contacts && delta > 0.0) {
          const ContactResult cr = contact_force(k, history.spring[q], dt, s.contact);
          fc = cr.force.force1;
          t1 += cr.force.torque1;
          t2 += cr.force.torque2;
          history.spring[q] = cr.spring;
          history.sliding[q] = cr.sliding ? 1 : 0;
          touching = true;
          max_overlap = std::max(max_overlap, delta / std::min(k.a1, k.a2));
        }
      }
      history.touching[q] = touching ? 1 : 0;
      if (!touching) {  // an open contact forgets its spring
        history.spring[q] = Vec3{};
        history.sliding[q] = 0;
      }
      buf.lubrication_force[q] = fl;
      buf.contact_force[q] = fc;
      buf.torque1[q] = t1;
      buf.torque2[q] = t2;
    }
  }

  int first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad)
  for (int i = 0; i < n; ++i) {
    const DragResult d = stokes_drag(p.radius[i], s.eta_f, p.velocity[i], p.angular_velocity[i],
                                     flow.velocity(p.position[i]), flow.angular_velocity);
    Vec3 f = d.force;
    Vec3 t = d.torque;
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      f += buf.lubrication_force[q] + buf.contact_force[q];
      t += buf.torque1[q];
    }
    for (int m = list.rev_first[i]; m < list.rev_first[i + 1]; ++m) {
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
