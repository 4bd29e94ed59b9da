// Verlet half list of pairs (i < j) with the lattice image of j, built from a
// cell list in the (possibly tilted) cell. A pair is listed when
//   abs(x_i - (x_j + H n)) < a_i + a_j + range + skin,
// `range` being the interaction range beyond contact (the lubrication cutoff).
// The list stays valid until a particle has moved, relative to the affine
// deformation of the cell, by more than half the skin (see needs_rebuild).
// The cell must be at least 2 list ranges wide along every lattice direction, so no
// pair can interact through two images (or a particle with itself); with fewer than
// 3 cells along a direction the stencil reaches the same cell through two different
// images, each checked once.
#pragma once

#include <cstdint>
#include <vector>

#include "box/box.hpp"

namespace rheodem {

// The lattice image of a listed pair's second particle. The list looks only into
// neighbouring cells, so each component is -1, 0 or 1, and the image is kept in one byte
// (code = 9 (n0 + 1) + 3 (n1 + 1) + (n2 + 1), 0..26) instead of three ints: a listed pair
// costs 9 bytes less, and the pair loop reads the code directly.
class PairImage {
 public:
  PairImage() = default;
  PairImage(const Image& n) : code_(std::uint8_t(9 * (n[0] + 1) + 3 * (n[1] + 1) + (n[2] + 1))) {}
  operator Image() const { return {code_ / 9 - 1, code_ / 3 % 3 - 1, code_ % 3 - 1}; }
  int operator[](int k) const { return Image(*this)[k]; }
  int code() const { return code_; }
  static PairImage from_code(int code) {
    PairImage m;
    m.code_ = std::uint8_t(code);
    return m;
  }

 private:
  std::uint8_t code_ = 13;  // (0, 0, 0)
};

struct PairList {
  std::vector<int> first;     // CSR offsets by i, size N + 1
  std::vector<int> partner;   // j of each pair
  std::vector<PairImage> image;  // lattice image of j
  std::vector<int> rev_first; // CSR offsets by j, size N + 1
  std::vector<int> rev_pair;  // pair indices in which the particle is j
  int most_owned = 0;         // the most pairs one particle owns (largest first[i + 1] - first[i])

  int size() const { return int(partner.size()); }
  int owner(int pair) const;  // i of a pair (binary search; for tests and output)
};

// Smallest plane width a cell needs for a list range (see above).
inline double minimum_cell_width(double list_range) { return 2.0 * list_range; }

class NeighbourList {
 public:
  NeighbourList(double range, double skin) : range_(range), skin_(skin) {}

  // Builds from positions inside the cell (fractional coordinates in [0,1)).
  void build(const Box& box, const std::vector<Vec3>& x, const std::vector<double>& radius);

  // True once the list may miss a pair: 2 max_i abs(u_i) + abs(D - I) r_max > skin,
  // with D = H H0^-1 the deformation of the cell since the build and u_i the
  // non-affine displacement x_i - D x_i(build). Also reports the largest u_i.
  bool needs_rebuild(const Box& box, const std::vector<Vec3>& x, double* max_displacement = nullptr) const;

  const PairList& pairs() const { return pairs_; }
  double range() const { return range_; }
  // Side of the cells the list bins particles into (the largest list distance).
  double cell_size(const std::vector<double>& radius) const;
  double skin() const { return skin_; }
  long builds() const { return builds_; }
  const std::vector<Vec3>& reference_positions() const { return x_ref_; }
  const Box& reference_box() const { return box_ref_; }

 private:
  double range_;
  double skin_;
  double max_list_range_ = 0.0;
  long builds_ = 0;
  PairList pairs_;
  std::vector<Vec3> x_ref_;
  Box box_ref_;
};

// All pairs within a_i + a_j + cutoff over all images (O(N^2), the reference the
// cell list is tested against). Pairs are returned with i < j, in no fixed order.
struct ReferencePair {
  int i, j;
  Image image;
};
std::vector<ReferencePair> brute_force_pairs(const Box& box, const std::vector<Vec3>& x,
                                             const std::vector<double>& radius, double cutoff);

}  // namespace rheodem
