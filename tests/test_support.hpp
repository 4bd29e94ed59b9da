// Shared fixtures of the time-loop tests: settings of a soft, quick model system and a
// relaxed packing.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <Eigen/Dense>

#include "init/packing.hpp"
#include "sim/simulation.hpp"

namespace rheodem::fixtures {

// A pair's forces and torques as one vector [F1, G1, F2, G2], F2 = -F1 (the rows of a pair
// block, overdamped/resistance_matrix.hpp).
inline Eigen::Matrix<double, 12, 1> stacked(const PairForce& f) {
  Eigen::Matrix<double, 12, 1> out;
  for (int x = 0; x < 3; ++x) {
    out(x) = f.force1[x];
    out(3 + x) = f.torque1[x];
    out(6 + x) = -f.force1[x];
    out(9 + x) = f.torque2[x];
  }
  return out;
}

// The whole text of a file (empty if it cannot be read).
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Two spheres (a = 0.5 and 0.7) overlapping by about 0.03, moving with `flow` and sphere 1
// also approaching and sliding: a pair every law of the stress acts on.
inline Particles touching_sliding_pair(const ImposedFlow& flow) {
  Particles p;
  p.add({0.47, 0.03, -0.01}, 0.5, 1, 1.0);
  p.add({-0.45, 0.0, 0.02}, 0.7, 2, 1.0);
  for (int i = 0; i < 2; ++i) p.velocity[i] = flow.velocity(p.position[i]);
  p.velocity[0] += Vec3{-0.01, 0.002, 0.001};
  return p;
}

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

// Steps a remapping (Kraynik-Reinelt) run and a run in the plainly deforming cell of the
// same lattice side by side to `strain`; returns the remaps of the first.
inline int step_side_by_side(Simulation& remapping, Simulation& plain, double strain) {
  int remaps = 0;
  CellEpoch last = remapping.deformation().epoch_at(0.0);
  while (remapping.strain() < strain - 1e-9) {
    remapping.step();
    plain.step();
    const CellEpoch e = remapping.deformation().epoch_at(remapping.strain());
    if (!(e == last)) ++remaps;
    last = e;
  }
  return remaps;
}

// Largest differences between two runs of the same particles (matched by id): position
// (minimum image in a's cell), velocity relative to the flow, and the largest velocity
// relative to the flow (the scale of the second).
struct RunDifference {
  double dx = 0.0, dv = 0.0, vmax = 0.0;
};
inline RunDifference run_difference(const Simulation& a, const Simulation& b) {
  const Particles p = in_id_order(a.particles()), q = in_id_order(b.particles());
  RunDifference d;
  for (std::size_t i = 0; i < p.size(); ++i) {
    d.dx = std::max(d.dx, norm(a.box().minimum_image(p.position[i], q.position[i])));
    d.dv = std::max(d.dv, norm(p.velocity[i] - q.velocity[i] - a.flow().gradient * (p.position[i] - q.position[i])));
    d.vmax = std::max(d.vmax, norm(p.velocity[i] - a.flow().velocity(p.position[i])));
  }
  return d;
}

}  // namespace rheodem::fixtures
