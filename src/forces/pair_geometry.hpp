// The geometry of a listed pair, built in one place for every part of the code that asks
// which laws act on a pair (the resistance matrix, the stress, contact statistics, the
// inertialess step): the pair loop's geometry stage (interactions.cpp) computes the same
// numbers in the same order, so a pair touches, or is lubricated, for all of them alike.
// Convention (paper): r = x1 - x2 points from particle j (2) to particle i (1), through
// the image of j that the list holds.
#pragma once

#include "box/box.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/pair_kinematics.hpp"
#include "neighbours/pair_list.hpp"
#include "state/particles.hpp"

namespace rheodem {

struct PairGeometry {
  int i = 0, j = 0, q = 0;  // the particles and the pair's index in the list
  Vec3 shift;               // H m: the translation of j's image
  Vec3 r;                   // x_i - (x_j + shift)
  double dist = 0.0;        // |r|
  Vec3 n;                   // r / |r|
  double a1 = 0.0, a2 = 0.0;
  double gap = 0.0;         // |r| - (a1 + a2); the overlap is -gap
  bool touching() const { return gap < 0.0; }
};

// Listed pair q of particle i.
inline PairGeometry listed_pair_geometry(const Box& box, const Particles& p, const PairList& list, int i, int q) {
  PairGeometry g;
  g.i = i;
  g.j = list.partner[q];
  g.q = q;
  g.shift = box.shift(list.image[q]);
  g.r = p.position[i] - (p.position[g.j] + g.shift);
  g.dist = norm(g.r);
  g.n = g.r / g.dist;
  g.a1 = p.radius[i];
  g.a2 = p.radius[g.j];
  g.gap = g.dist - (g.a1 + g.a2);
  return g;
}

// The pair's kinematics: its geometry and the particles' velocities, j's carried to its
// image (U_j + Gamma H m: the imposed flow's offset between periodic images).
inline PairKinematics pair_kinematics(const PairGeometry& g, const ImposedFlow& flow, const Particles& p) {
  PairKinematics k;
  k.r = g.r;
  k.a1 = g.a1;
  k.a2 = g.a2;
  k.U1 = p.velocity[g.i];
  k.U2 = p.velocity[g.j] + flow.gradient * g.shift;
  k.W1 = p.angular_velocity[g.i];
  k.W2 = p.angular_velocity[g.j];
  return k;
}

// f(geometry) for every listed pair, in list order (serial: sums made in it do not depend
// on the thread count).
template <class F>
void for_each_listed_pair(const Box& box, const Particles& p, const PairList& list, F&& f) {
  const int n = int(p.size());
  for (int i = 0; i < n; ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) f(listed_pair_geometry(box, p, list, i, q));
}

}  // namespace rheodem
