// Shared fixtures of the time-loop tests: settings of a soft, quick model system and a
// relaxed packing.
#pragma once

#include "init/packing.hpp"
#include "sim/simulation.hpp"

namespace rheodem::fixtures {

// eta_f = 0.1, lubrication as in the paper (a = 0.5), soft contacts k_n = 2000, mu = 1.
inline SimulationSettings model_settings(FlowKind k, double rate, double dt) {
  SimulationSettings s;
  s.flow = k;
  s.gradient = preset_gradient(k);
  s.boundaries = k == FlowKind::shear ? Boundaries::lees_edwards : Boundaries::deforming;
  s.rate = rate;
  s.dt = dt;
  s.skin = 0.1;
  s.max_overlap = 0.2;
  s.interactions.eta_f = 0.1;
  s.interactions.lub = {0.1, 0.025, 0.0005};
  s.interactions.contact = {2000.0, 2000.0 * 2 / 7.0, 1.0};
  return s;
}

inline PackingResult packing(int n, double phi, std::uint64_t seed, Vec3 aspect = {1, 1, 1}) {
  PackingSpec p;
  p.n = n;
  p.phi = phi;
  p.seed = seed;
  p.shape = diagonal_matrix(aspect);
  return random_packing(p);
}

// A relaxed packing in a cell of any shape (lattice vectors as columns, scaled to phi).
inline PackingResult packing_in(const Mat3& shape, int n, double phi, std::uint64_t seed) {
  PackingSpec p;
  p.n = n;
  p.phi = phi;
  p.seed = seed;
  p.shape = shape;
  return random_packing(p);
}

}  // namespace rheodem::fixtures
