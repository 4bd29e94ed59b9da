#include "neighbours/spatial_order.hpp"

#include <algorithm>
#include <cstdint>

#include "neighbours/cell_list.hpp"

namespace rheodem {

namespace {
// Interleaves the low 21 bits of v with two zero bits between each.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
std::uint64_t morton(int a, int b, int c) {
  return spread_bits(std::uint64_t(a)) << 2 | spread_bits(std::uint64_t(b)) << 1 |
         spread_bits(std::uint64_t(c));
}
}  // namespace

std::vector<int> spatial_order(const Box& box, const std::vector<Vec3>& x, double bin) {
  const CellList cl = bin_particles(box, x, bin);
  const auto& nc = cl.cells;
  const int ncell = nc[0] * nc[1] * nc[2];
  std::vector<std::pair<std::uint64_t, int>> keyed(ncell);
  for (int a = 0; a < nc[0]; ++a)
    for (int b = 0; b < nc[1]; ++b)
      for (int c = 0; c < nc[2]; ++c) {
        const int cell = cl.index(a, b, c);
        keyed[cell] = {morton(a, b, c), cell};
      }
  std::sort(keyed.begin(), keyed.end());
  std::vector<int> order;
  order.reserve(x.size());
  for (const auto& [key, cell] : keyed)
    for (int m = cl.start[cell]; m < cl.start[cell + 1]; ++m) order.push_back(cl.members[m]);
  return order;
}

std::vector<int> inverse_permutation(const std::vector<int>& order) {
  std::vector<int> inverse(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) inverse[order[k]] = int(k);
  return inverse;
}

}  // namespace rheodem
