#include "box/matrix_exponential.hpp"

#include <cmath>

namespace rheodem {

Mat3 matrix_exponential(const Mat3& a) {
  const bool diagonal = a(0, 1) == 0 && a(0, 2) == 0 && a(1, 0) == 0 && a(1, 2) == 0 &&
                        a(2, 0) == 0 && a(2, 1) == 0;
  if (diagonal) {
    Mat3 r;
    for (int k = 0; k < 3; ++k) r(k, k) = std::exp(a(k, k));
    return r;
  }
  const bool strictly_upper = a(0, 0) == 0 && a(1, 1) == 0 && a(2, 2) == 0 && a(1, 0) == 0 &&
                              a(2, 0) == 0 && a(2, 1) == 0;
  if (strictly_upper) return Mat3::identity() + a + 0.5 * (a * a);  // A^3 = 0
  double norm1 = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) norm1 = std::max(norm1, std::abs(a(i, j)));
  int squarings = 0;
  while (norm1 * 3.0 > 0.5) {
    norm1 *= 0.5;
    ++squarings;
  }
  const Mat3 b = std::ldexp(1.0, -squarings) * a;
  Mat3 term = Mat3::identity(), sum = Mat3::identity();
  for (int k = 1; k <= 18; ++k) {
    term = (1.0 / k) * (term * b);
    sum += term;
  }
  for (int s = 0; s < squarings; ++s) sum = sum * sum;
  return sum;
}

}  // namespace rheodem
