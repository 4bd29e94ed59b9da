#include "sim/initial_cell.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "box/deformation.hpp"
#include "core/constants.hpp"
#include "neighbours/pair_list.hpp"
#include "sim/simulation.hpp"

namespace rheodem {

Vec3 initial_aspect(const Config& c, const Mat3& g) {
  const bool diagonal = g(0, 1) == 0 && g(0, 2) == 0 && g(1, 2) == 0;
  const std::string& shape = c.system.box;
  if (shape == "aspect") return c.system.box_aspect;
  if (shape == "cube" || c.flow.type == "shear" || !diagonal) return {1.0, 1.0, 1.0};
  Vec3 r;
  for (int k = 0; k < 3; ++k) {
    if (shape == "window_cube")
      r[k] = std::exp(-g(k, k) * 0.5 * (c.run.window_start + c.run.window_end));
    else
      r[k] = std::exp(std::max(0.0, -g(k, k) * c.run.strain));
  }
  return r;
}

Box initial_packing_box(const Config& c, const Mat3& g) {
  const double a = c.system.radius, b = a * c.system.radius_ratio;
  const double solid = 0.5 * c.system.N * 4.0 / 3.0 * kPi * (a * a * a + b * b * b);
  const Vec3 r = initial_aspect(c, g);
  const double scale = std::cbrt(solid / c.system.phi / (r.x * r.y * r.z));
  return Box::triclinic(scale * r.x, scale * r.y, scale * r.z);
}

double box_limit_strain(const Deformation& d, const Config& c) {
  if (c.flow.type == "shear") return std::numeric_limits<double>::infinity();
  return collapse_strain(d, minimum_cell_width(list_range(c)), c.run.strain);
}

double fresh_box_limit(const Config& c) {
  const Mat3 g = simulation_settings(c, 1.0).gradient;
  return box_limit_strain(AffineDeformation(initial_packing_box(c, g), g), c);
}

double list_range(const Config& c) {
  const double a = c.system.radius;
  const double range = c.lubrication.enabled ? c.lubrication.h_cut * a : 0.0;
  return 2.0 * a * c.system.radius_ratio + range + c.neighbours.skin * a;
}

}  // namespace rheodem
