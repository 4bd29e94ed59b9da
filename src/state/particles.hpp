// Particle state as structure of arrays: one contiguous array per quantity.
// Index i is the particle's identity for the whole run (id = i + 1 in dumps).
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

  std::size_t size() const { return position.size(); }

  // Adds a sphere of given radius and density at rest.
  void add(const Vec3& x, double r, int species, double density);
};

// Sum of particle volumes (4/3) pi r^3.
double solid_volume(const Particles& p);

}  // namespace rheodem
