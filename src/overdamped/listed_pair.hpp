// The kinematics of a listed pair as the inertialess integrator's pair sums use them.
#pragma once

#include "box/box.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/pair_kinematics.hpp"
#include "neighbours/pair_list.hpp"
#include "state/particles.hpp"

namespace rheodem {

// Listed pair q of particle i (partner j): x_i - (x_j + H m), through the pair's image.
inline Vec3 listed_pair_separation(const Box& box, const Particles& p, const PairList& list, int i, int q) {
  return p.position[i] - (p.position[list.partner[q]] + box.shift(list.image[q]));
}

// Listed pair q of particle i (partner j): r = x_i - (x_j + H m) through the pair's image,
// the radii, and the velocities, j's carried to its image (U_j + Gamma H m: the imposed
// flow's offset between periodic images).
inline PairKinematics listed_pair_kinematics(const Box& box, const ImposedFlow& flow, const Particles& p,
                                             const PairList& list, int i, int q) {
  const int j = list.partner[q];
  const Vec3 shift = box.shift(list.image[q]);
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

}  // namespace rheodem
