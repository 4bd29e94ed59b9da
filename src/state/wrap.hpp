// Bringing particles back into the periodic cell. A particle moved by a lattice
// translation H m takes the velocity of that image of itself in the imposed flow:
// U -> U - Gamma H m (the Lees-Edwards velocity remap in a deforming cell).
#pragma once

#include "box/box.hpp"
#include "state/particles.hpp"

namespace rheodem {

struct WrapReport {
  int moved = 0;            // particles translated by a lattice vector
  int farthest = -1;        // particle with the largest lattice translation
  int largest_image = 0;    // its largest |m_k|
  int non_finite = -1;      // first particle with a non-finite position (left unwrapped)
};

WrapReport wrap_particles(const Box& box, const Mat3& velocity_gradient, Particles& p);

}  // namespace rheodem
