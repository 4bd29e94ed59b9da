// Particle state as structure of arrays: one contiguous array per quantity.
// The storage order changes when particles are sorted in space (at neighbour-list
// rebuilds, for cache locality); id[i] is the particle's identity for the whole run
// (0-based; dumps write id + 1).
#pragma once

#include <cstddef>
#include <vector>

#include "core/vec3.hpp"

namespace rheodem {

struct Particles {
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;          // lab-frame translational velocity U
  std::vector<Vec3> angular_velocity;  // W
  std::vector<Vec3> force;             // total force of the last evaluation
  std::vector<Vec3> torque;
  std::vector<double> radius;
  std::vector<double> mass;
  std::vector<double> inertia;         // moment of inertia (2/5) m r^2
  std::vector<int> type;               // 1 = small (radius a), 2 = large
  std::vector<int> id;                 // identity, 0 .. N-1, whatever the storage order

  std::size_t size() const { return position.size(); }

  // Adds a sphere of given radius and density at rest, with the next id.
  void add(const Vec3& x, double r, int species, double density);

  // Reorders storage: new index k holds the particle that was at order[k].
  void permute(const std::vector<int>& order);

  // Storage index of each id (the inverse of `id`).
  std::vector<int> index_of_id() const;
};

// A copy stored in id order (index = id), e.g. to compare runs particle by particle.
Particles in_id_order(const Particles& p);

// True if `id` is a permutation of 0 .. N-1 and every array has N entries.
bool consistent(const Particles& p);

// Sum of particle volumes (4/3) pi r^3.
double solid_volume(const Particles& p);

}  // namespace rheodem
