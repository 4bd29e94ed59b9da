// Spatial sort of the particles for cache locality: particles that are close in
// space get close storage indices, so the pair loop reads neighbours' data from
// memory it has just touched. The order is that of the cells of a cell list (bins
// in fractional coordinates of side >= `bin`) visited along a Morton (Z-order)
// curve, which keeps cells adjacent in all three directions close in the sequence;
// within a cell particles keep their previous relative order. Deterministic: it
// depends only on the positions and the previous order.
#pragma once

#include <vector>

#include "box/box.hpp"

namespace rheodem {

// order[k] = index (in the current storage) of the particle to store at k.
// Positions must be inside the cell (fractional coordinates in [0,1)).
std::vector<int> spatial_order(const Box& box, const std::vector<Vec3>& x, double bin);

// inverse[order[k]] = k.
std::vector<int> inverse_permutation(const std::vector<int>& order);

}  // namespace rheodem
