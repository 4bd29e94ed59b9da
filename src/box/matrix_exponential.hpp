// exp(A) for the 3x3 velocity gradients that deform the cell. Diagonal matrices use
// std::exp on each entry (the exact exponential of each length, to rounding);
// nilpotent upper-triangular ones (shear) the finite series I + A + A^2/2; anything
// else scaling and squaring with a Taylor series, accurate to a few ulps.
#pragma once

#include "core/vec3.hpp"

namespace rheodem {

Mat3 matrix_exponential(const Mat3& a);

}  // namespace rheodem
