// Velocity-Verlet for translation and rotation, split in its three stages so the
// simulation loop can put the force evaluation between them:
//   kick(dt/2) -> drift(dt) -> forces(x(t+dt), v(t+dt/2)) -> kick(dt/2).
// Velocity-dependent forces (lubrication, drag) see the half-step velocities, as in
// LAMMPS's fix nve/sphere; for a damping c on a mass m this is stable for dt < 2 m/c.
#pragma once

#include "state/particles.hpp"

namespace rheodem {

inline void kick(Particles& p, double dt) {
  const int n = int(p.size());
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    p.velocity[i] += (dt / p.mass[i]) * p.force[i];
    p.angular_velocity[i] += (dt / p.inertia[i]) * p.torque[i];
  }
}

inline void drift(Particles& p, double dt) {
  const int n = int(p.size());
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) p.position[i] += dt * p.velocity[i];
}

}  // namespace rheodem
