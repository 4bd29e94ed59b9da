#include "state/wrap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace rheodem {

WrapReport wrap_particles(const Box& box, const Mat3& velocity_gradient, Particles& p) {
  WrapReport report;
  const int n = int(p.size());
  for (int i = 0; i < n; ++i) {
    const Vec3& x = p.position[i];
    if (!(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z))) {
      if (report.non_finite < 0) report.non_finite = i;
      continue;
    }
    const Image m = box.image_of(x);
    if (m[0] == 0 && m[1] == 0 && m[2] == 0) continue;
    const Vec3 shift = box.shift(m);
    p.position[i] -= shift;
    // Rounding can leave a coordinate at exactly the upper face; nudge it in.
    const Vec3 s = box.to_fractional(p.position[i]);
    Image fix{};
    for (int k = 0; k < 3; ++k) fix[k] = s[k] >= 1.0 ? 1 : (s[k] < 0.0 ? -1 : 0);
    Vec3 total = shift;
    if (fix[0] || fix[1] || fix[2]) {
      const Vec3 extra = box.shift(fix);
      p.position[i] -= extra;
      total += extra;
    }
    p.velocity[i] -= velocity_gradient * total;
    ++report.moved;
    const int big = std::max({std::abs(m[0]), std::abs(m[1]), std::abs(m[2])});
    if (big > report.largest_image) {
      report.largest_image = big;
      report.farthest = i;
    }
  }
  return report;
}

}  // namespace rheodem
