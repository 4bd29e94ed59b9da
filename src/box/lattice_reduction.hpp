// Reduction of a lattice basis to its most compact equivalent: the same lattice
// (H' = H U with U an integer matrix of determinant +1) spanned by the shortest,
// most nearly orthogonal vectors. A deforming cell stays usable for a neighbour list
// as long as its reduced basis has wide lattice planes; this is what lets the
// Kraynik-Reinelt cells (kraynik_reinelt.hpp) run to unbounded strain.
//
// Algorithm: LLL reduction (Lenstra, Lenstra & Lovasz, Math. Ann. 261, 515, 1982;
// delta = 0.99) followed by a greedy pass that replaces any vector b_k by
// b_k + c_i b_i + c_j b_j (c in -2..2) while that makes it strictly shorter, the
// vectors kept sorted by length. In three dimensions the result satisfies
// Minkowski's conditions (no vector shortened by adding integer combinations of the
// others with coefficients of magnitude <= 2), so it is the Minkowski-reduced basis:
// unique up to signs and ties between equal lengths. Signs are then fixed from the
// lattice itself (each of the first two vectors has its largest component positive,
// the third makes det H' > 0), so the result depends on the lattice and hardly on the
// input basis. Deterministic; costs a few microseconds.
#pragma once

#include <array>
#include <cstdint>

#include "core/vec3.hpp"

namespace rheodem {

// Integer 3x3 matrix, row-major like Mat3.
using IntMat3 = std::array<std::array<std::int64_t, 3>, 3>;

IntMat3 int_identity();
IntMat3 operator*(const IntMat3& a, const IntMat3& b);
std::int64_t determinant(const IntMat3& a);
Mat3 to_real(const IntMat3& a);

struct ReducedBasis {
  Mat3 lattice;       // H U, columns the reduced lattice vectors
  IntMat3 transform;  // U, det U = +1
};

// The lattice must be non-degenerate with positive volume.
ReducedBasis reduce_lattice(const Mat3& h);

// Smallest distance between parallel lattice planes of a basis (its thinnest width).
double smallest_plane_width(const Mat3& h);

}  // namespace rheodem
