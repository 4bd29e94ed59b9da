#include "box/box.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rheodem {

Box::Box(const Mat3& lattice) : h_(lattice) {
  volume_ = determinant(h_);
  if (!(volume_ > 0.0)) throw std::invalid_argument("box lattice must have positive volume");
  h_inv_ = inverse(h_);
  origin_ = -0.5 * (h_ * Vec3{1.0, 1.0, 1.0});
}

Box Box::triclinic(double lx, double ly, double lz, double xy, double xz, double yz) {
  Mat3 h;
  h(0, 0) = lx;
  h(0, 1) = xy;
  h(1, 1) = ly;
  h(0, 2) = xz;
  h(1, 2) = yz;
  h(2, 2) = lz;
  return Box(h);
}

Image Box::image_of(const Vec3& x) const {
  const Vec3 s = to_fractional(x);
  return {std::int32_t(std::floor(s.x)), std::int32_t(std::floor(s.y)),
          std::int32_t(std::floor(s.z))};
}

double Box::plane_width(int k) const {
  const Vec3 u = vector((k + 1) % 3);
  const Vec3 v = vector((k + 2) % 3);
  return volume_ / norm(cross(u, v));
}

Vec3 Box::minimum_image(const Vec3& x1, const Vec3& x2) const {
  Vec3 ds = h_inv_ * (x1 - x2);
  ds.x -= std::round(ds.x);
  ds.y -= std::round(ds.y);
  ds.z -= std::round(ds.z);
  // The rounded fractional separation is the shortest image only up to one
  // lattice step in a tilted cell: check the neighbouring images as well.
  Vec3 best = h_ * ds;
  double best2 = norm2(best);
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        const Vec3 c = h_ * Vec3{ds.x + i, ds.y + j, ds.z + k};
        const double c2 = norm2(c);
        if (c2 < best2) {
          best2 = c2;
          best = c;
        }
      }
  return best;
}

std::string describe_cell(const Box& b) {
  const Mat3& h = b.lattice();
  char buf[256];
  bool orthogonal = true;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j && h(i, j) != 0.0) orthogonal = false;
  if (orthogonal) {
    std::snprintf(buf, sizeof buf, "%.4g x %.4g x %.4g", h(0, 0), h(1, 1), h(2, 2));
  } else {
    std::snprintf(buf, sizeof buf, "lattice vectors of length %.4g, %.4g, %.4g, thinnest width %.4g",
                  norm(b.vector(0)), norm(b.vector(1)), norm(b.vector(2)),
                  std::min({b.plane_width(0), b.plane_width(1), b.plane_width(2)}));
  }
  return buf;
}

}  // namespace rheodem
