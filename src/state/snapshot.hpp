// Everything a checkpoint must restore for a bit-identical continuation of a run: the
// particles, the cell and its history, the neighbour list's reference, the contacts'
// springs and, for a stress-controlled run, its clock.
#pragma once

#include <vector>

#include "core/vec3.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {

struct SimulationSnapshot {
  Particles particles;
  Mat3 initial_lattice;
  Mat3 lattice;        // the cell at this step
  Mat3 velocity_gradient;  // Gamma of the run that wrote it
  long step = 0;
  std::vector<Vec3> reference_positions;  // positions at the last neighbour build
  Mat3 reference_lattice;                 // cell at the last neighbour build
  long neighbour_builds = 0;
  std::vector<StoredContact> contacts;
  // The clock of a stress-controlled run (its strain is not step * rate * dt): time, strain,
  // the last step's dt and the rate solved at this state. Zero otherwise.
  double time = 0.0;
  double strain = 0.0;
  double dt = 0.0;
  double rate = 0.0;
};

}  // namespace rheodem
