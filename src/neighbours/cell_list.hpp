// Binning of particles into cells aligned with the lattice vectors (bins in
// fractional coordinates), so that any pair closer than `range` lies in the same
// or an adjacent cell, however the cell is tilted.
#pragma once

#include <array>
#include <vector>

#include "box/box.hpp"

namespace rheodem {

struct CellList {
  std::array<int, 3> cells{};      // cells along each lattice vector
  std::vector<int> start;          // CSR offsets, size (number of cells + 1)
  std::vector<int> members;        // particle indices, grouped by cell, ascending
  std::vector<int> cell_of;        // cell of each particle

  int index(int ia, int ib, int ic) const { return (ia * cells[1] + ib) * cells[2] + ic; }
};

// Number of cells along each lattice vector for a given interaction range: the
// largest count whose cells are at least `range` thick (0 if the cell is thinner
// than `range` in some direction), thickened evenly until there are at most
// `max_cells` of them.
std::array<int, 3> cell_counts(const Box& box, double range, double max_cells = 1e18);

// Positions must be inside the cell (fractional coordinates in [0,1)). At most
// max(10^5, 64 N) cells.
CellList bin_particles(const Box& box, const std::vector<Vec3>& x, double range);

}  // namespace rheodem
