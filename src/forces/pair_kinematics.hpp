// What a pair law needs to know about a pair: geometry and rigid-body velocities.
// Convention (paper): r = x1 - x2 points from particle 2 to particle 1, n = r/abs(r);
// for a periodic image, x2 and U2 already include the image translation and the
// imposed-flow velocity difference across the cell.
#pragma once

#include "core/vec3.hpp"

namespace rheodem {

struct PairKinematics {
  Vec3 r;          // x1 - x2
  double a1 = 0.0, a2 = 0.0;
  Vec3 U1, U2;     // translational velocities
  Vec3 W1, W2;     // angular velocities
};

// Force on particle 1 (particle 2 receives -force1) and the torque on each.
struct PairForce {
  Vec3 force1;
  Vec3 torque1;
  Vec3 torque2;
};

}  // namespace rheodem
