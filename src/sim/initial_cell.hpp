// The starting shape of the periodic cell and the strain it can take.
//
// A cell that deforms affinely without remapping (every flow but simple shear) thins
// along its contracting directions; below `minimum_cell_width` (2 neighbour-list
// ranges) a pair could interact through two images. For a diagonal gradient G the
// lengths are L_k(s) = L_k(0) exp(G_kk s), so over a run of strain S the smallest
// length of direction k is L_k(0) min(1, exp(G_kk S)). Choices:
//   "auto" (shear: a cube; otherwise the shape maximising the smallest length over
//          [0, S]: L_k(0) proportional to exp(max(0, -G_kk S)), e.g. 9.5 : 9.5 : 1 for
//          uniaxial extension to S = 4.5),
//   "cube", "window_cube" (a cube at the middle s_m of the averaging window:
//          L_k(0) proportional to exp(-G_kk s_m)), or explicit relative lengths.
// Kraynik-Reinelt boundaries fix the starting cell instead (a rotated cube or square
// prism, kraynik_reinelt.hpp) and never thin it.
#pragma once

#include "box/box.hpp"
#include "box/deformation.hpp"
#include "core/vec3.hpp"
#include "config/config.hpp"

namespace rheodem {

// Relative lengths of the starting orthogonal cell for a fresh packing in a deforming cell.
Vec3 initial_aspect(const Config& c, const Mat3& gradient_per_rate);

// The lattice vectors (columns, any volume) of the cell a fresh packing starts in.
Mat3 initial_shape(const Config& c);

// The cell a fresh packing of this configuration starts in.
Box initial_packing_box(const Config& c);

// The strain at which a deforming cell's smallest width falls below
// minimum_cell_width(list_range(c)) (0: already at the start; infinity: never before
// run.strain, and always for simple shear, whose cell is remapped).
double box_limit_strain(const Deformation& d, const Config& c);

// The same for a run that starts in the cell `start` (a state file's).
double box_limit_from(const Config& c, const Box& start);

// For a fresh packing: the strain at which its cell's smallest width falls below
// minimum_cell_width(list_range(c)) (0: already at the start; infinity: never before
// run.strain, and always for simple shear, whose cell is remapped).
double fresh_box_limit(const Config& c);

// The neighbour-list range of the configuration (largest pair cutoff plus skin).
double list_range(const Config& c);

}  // namespace rheodem
