#include "sim/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "box/lattice_reduction.hpp"
#include "core/constants.hpp"

namespace rheodem {

double Segment::cell_strain(double tau) const {
  return oscillatory ? amplitude * std::sin(frequency * tau) : rate * tau;
}

double Segment::rate_at(double tau) const {
  return oscillatory ? amplitude * frequency * std::cos(frequency * tau) : rate;
}

std::vector<long> segment_begins(const std::vector<Segment>& segments, double dt) {
  std::vector<long> b{0};
  for (const Segment& s : segments) {
    if (!std::isfinite(s.strain)) {
      b.push_back(std::numeric_limits<long>::max());
      break;
    }
    b.push_back(b.back() + long(std::llround(s.duration() / dt)));
  }
  return b;
}

int segment_of(const std::vector<long>& begins, long step) {
  int k = 0;
  while (k + 2 < int(begins.size()) && step > begins[k + 1]) ++k;
  return k;
}

std::unique_ptr<Deformation> segment_deformation(const std::vector<Segment>& segments, int k,
                                                 const Mat3& start) {
  const Segment& s = segments[k];
  try {
    return make_deformation(s.boundaries, Box(start), s.gradient);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("protocol segment " + std::to_string(k + 1) + " (" + flow_name(s.flow) +
                             ", " + boundaries_name(s.boundaries) + " boundaries): " + e.what());
  }
}

std::vector<Mat3> segment_start_cells(const std::vector<Segment>& segments, const std::vector<long>& begins,
                                      const Mat3& initial, double dt) {
  std::vector<Mat3> start{initial};
  for (std::size_t k = 0; k + 1 < segments.size() && k + 1 < begins.size() - 1; ++k) {
    const auto law = segment_deformation(segments, int(k), start.back());
    const double tau = double(begins[k + 1] - begins[k]) * dt;
    start.push_back(law->box_at(segments[k].cell_strain(tau)).lattice());
  }
  return start;
}

double protocol_box_limit(const std::vector<Segment>& segments, const Mat3& initial, double dt,
                          double min_width) {
  const std::vector<long> begins = segment_begins(segments, dt);
  const std::vector<Mat3> start = segment_start_cells(segments, begins, initial, dt);
  double offset = 0.0;
  for (std::size_t k = 0; k < start.size(); ++k) {
    const Segment& s = segments[k];
    const auto law = segment_deformation(segments, int(k), start[k]);
    const double length = std::min(s.strain, double(begins[k + 1] - begins[k]) * dt * s.rate);
    if (!s.oscillatory) {
      const double c = collapse_strain(*law, min_width, length);
      if (std::isfinite(c)) return offset + c;
    } else {
      // The cell repeats every period: scan the first one (or the segment, if shorter).
      const double span = std::min(s.duration(), 2.0 * kPi / s.frequency);
      const int samples = 2000;
      for (int j = 0; j <= samples; ++j) {
        const double tau = span * j / samples;
        if (smallest_plane_width(law->box_at(s.cell_strain(tau)).lattice()) < min_width)
          return offset + s.rate * tau;
      }
    }
    offset += length;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace rheodem
