// Initial state: N/2 spheres of radius a and N/2 of radius ratio*a placed uniformly at
// random in a periodic cell of given shape (a cube by default; any lattice) at volume fraction phi, then relaxed to minimal
// overlap by FIRE minimisation (Bitzek et al., PRL 97, 170201, 2006) of the harmonic
// overlap energy sum delta^2 / 2. Below jamming the overlaps vanish; above it
// (phi beyond ~0.65 for this mixture) the packing keeps a finite, reported overlap.
// Deterministic for a seed, and independent of the thread count.
#pragma once

#include <cstdint>
#include <functional>

#include "box/box.hpp"
#include "state/particles.hpp"

namespace rheodem {

struct PackingSpec {
  int n = 0;
  double phi = 0.0;
  double radius = 0.5;
  double radius_ratio = 1.4;
  double density = 1.0;
  std::uint64_t seed = 1;
  Mat3 shape = Mat3::identity();  // the cell's lattice vectors (columns), scaled to the volume
  double overlap_tolerance = 1e-4;  // stop when max overlap / smaller radius falls below
  int max_iterations = 200000;
};

struct PackingResult {
  Particles particles;
  Box box;
  double max_overlap = 0.0;   // largest overlap / smaller radius of its pair, at the end
  int iterations = 0;
  bool converged = false;     // overlap tolerance reached (false: at a jammed minimum or limit)
};

// `progress(iteration, max_overlap)` is called every ten iterations when set (it may throw
// to stop the relaxation).
PackingResult random_packing(const PackingSpec& spec,
                             const std::function<void(int, double)>& progress = {});

}  // namespace rheodem
