#include "neighbours/cell_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rheodem {

std::array<int, 3> cell_counts(const Box& box, double range, double max_cells) {
  double n[3];
  double total = 1.0;
  for (int k = 0; k < 3; ++k) {
    n[k] = std::floor(box.plane_width(k) / range);
    total *= std::max(n[k], 1.0);
  }
  // Fewer, thicker cells still hold every pair closer than `range` in neighbouring cells.
  if (total > max_cells) {
    const double shrink = std::cbrt(total / max_cells);
    for (double& v : n) v = std::max(1.0, std::floor(v / shrink));
  }
  std::array<int, 3> out{};
  for (int k = 0; k < 3; ++k) out[k] = int(std::min(n[k], 1e9));
  return out;
}

CellList bin_particles(const Box& box, const std::vector<Vec3>& x, double range) {
  CellList cl;
  // A very dilute system gets thicker cells, so memory stays linear in N (dense systems,
  // about one cell per particle, never reach the cap: their cells are unchanged).
  cl.cells = cell_counts(box, range, std::max(1e5, 64.0 * double(x.size())));
  for (int k = 0; k < 3; ++k)
    if (cl.cells[k] < 1) throw std::invalid_argument("cell thinner than interaction range");
  const int ncell = cl.cells[0] * cl.cells[1] * cl.cells[2];
  const int n = int(x.size());
  cl.cell_of.resize(n);
  cl.start.assign(ncell + 1, 0);
  for (int i = 0; i < n; ++i) {
    const Vec3 s = box.to_fractional(x[i]);
    std::array<int, 3> c{};
    for (int k = 0; k < 3; ++k) {
      // s is in [0,1); floor(s*n) can round up to n for s just below 1.
      c[k] = std::min(cl.cells[k] - 1, std::max(0, int(std::floor(s[k] * cl.cells[k]))));
    }
    cl.cell_of[i] = cl.index(c[0], c[1], c[2]);
    ++cl.start[cl.cell_of[i] + 1];
  }
  for (int c = 0; c < ncell; ++c) cl.start[c + 1] += cl.start[c];
  cl.members.resize(n);
  std::vector<int> fill(cl.start.begin(), cl.start.end() - 1);
  for (int i = 0; i < n; ++i) cl.members[fill[cl.cell_of[i]]++] = i;
  return cl;
}

}  // namespace rheodem
