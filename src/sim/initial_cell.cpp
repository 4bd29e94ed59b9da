#include "sim/initial_cell.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "box/deformation.hpp"
#include "core/constants.hpp"
#include "neighbours/pair_list.hpp"
#include "config/derived.hpp"
#include "sim/protocol.hpp"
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

Mat3 initial_shape(const Config& c) {
  const SimulationSettings s = simulation_settings(c, 1.0);
  if (s.protocol.empty()) {
    if (const auto shape = required_cell_shape(s.boundaries, s.gradient)) return *shape;
    return diagonal_matrix(initial_aspect(c, s.gradient));
  }
  for (const Segment& seg : s.protocol)
    if (const auto shape = required_cell_shape(seg.boundaries, seg.gradient)) return *shape;
  if (c.system.box != "auto") return diagonal_matrix(initial_aspect(c, s.gradient));
  // The lengths of an orthogonal cell under diagonal segments follow the accumulated log
  // strain d_k(s); the auto shape makes the smallest length over the whole protocol the
  // same along every axis: L_k(0) proportional to exp(-min_s d_k(s)). Shear segments
  // (Lees-Edwards) change no length.
  Vec3 d, lowest;
  for (const Segment& seg : s.protocol) {
    const bool diagonal = seg.gradient(0, 1) == 0 && seg.gradient(0, 2) == 0 && seg.gradient(1, 0) == 0 &&
                          seg.gradient(1, 2) == 0 && seg.gradient(2, 0) == 0 && seg.gradient(2, 1) == 0;
    if (!diagonal) continue;
    for (int k = 0; k < 3; ++k) {
      const double gk = seg.gradient(k, k);
      if (seg.oscillatory) {
        lowest[k] = std::min(lowest[k], d[k] - std::abs(gk) * seg.amplitude);
        d[k] += gk * seg.cell_strain(seg.duration());
      } else {
        d[k] += gk * seg.strain;
        lowest[k] = std::min(lowest[k], d[k]);
      }
    }
  }
  return diagonal_matrix({std::exp(-lowest.x), std::exp(-lowest.y), std::exp(-lowest.z)});
}

Box initial_packing_box(const Config& c) {
  const double a = c.system.radius, b = a * c.system.radius_ratio;
  const double solid = 0.5 * c.system.N * 4.0 / 3.0 * kPi * (a * a * a + b * b * b);
  const Mat3 shape = initial_shape(c);
  return Box(std::cbrt(solid / c.system.phi / determinant(shape)) * shape);
}

double box_limit_strain(const Deformation& d, const Config& c) {
  // A Lees-Edwards cell stays as it is; every other law is checked, Kraynik-Reinelt
  // cells too: theirs is bounded but may still be too thin for a small system.
  if (c.flow.type == "shear" && c.protocol.empty()) return std::numeric_limits<double>::infinity();
  return collapse_strain(d, minimum_cell_width(list_range(c)), c.run.strain);
}

double box_limit_from(const Config& c, const Box& start) {
  const SimulationSettings s = simulation_settings(c, 1.0);
  if (!s.protocol.empty())
    return protocol_box_limit(s.protocol, start.lattice(), derive(c).dt, minimum_cell_width(list_range(c)));
  return box_limit_strain(*make_deformation(s.boundaries, start, s.gradient), c);
}

double fresh_box_limit(const Config& c) { return box_limit_from(c, initial_packing_box(c)); }

double list_range(const Config& c) {
  const double a = c.system.radius;
  const double range = reach_beyond_contact(interaction_settings(c));
  return 2.0 * a * c.system.radius_ratio + range + c.neighbours.skin * a;
}

}  // namespace rheodem
