// How the periodic cell moves with strain. A deformation law maps the strain
// g t to the cell and to an epoch, which identifies the basis the law uses: it changes
// whenever the law remaps the cell onto an equivalent lattice (so stored image indices
// become invalid and the neighbour list must be rebuilt). New flows add a law here;
// nothing else in the geometry changes.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "box/box.hpp"

namespace rheodem {

// Equal epochs: the same basis, moving continuously; different: a remap in between.
struct CellEpoch {
  std::array<std::int64_t, 11> key{};
  friend bool operator==(const CellEpoch&, const CellEpoch&) = default;
};

struct CellState {
  Box box;
  CellEpoch epoch;
};

class Deformation {
 public:
  virtual ~Deformation() = default;
  // Cell and epoch at a given strain (computed from the initial cell, never accumulated).
  virtual CellState cell_at(double strain) const = 0;
  Box box_at(double strain) const { return cell_at(strain).box; }
  CellEpoch epoch_at(double strain) const { return cell_at(strain).epoch; }
};

// Simple shear by a tilted cell, equivalent to Lees-Edwards boundaries:
// L_xy(strain) = L_xy(0) + L_y strain, brought back into [-L_x/2, L_x/2) by
// subtracting whole lattice vectors a (b -> b - k a, an equivalent lattice).
class ShearDeformation final : public Deformation {
 public:
  explicit ShearDeformation(const Box& initial);
  CellState cell_at(double strain) const override;

 private:
  double raw_tilt(double strain) const;
  Box initial_;
};

// Any constant velocity gradient Gamma = g G without remapping: H(strain) = exp(G strain) H(0).
// For the paper's extensional flows G is diagonal and each length grows or shrinks as the
// exact exponential L(0) exp(G_kk strain); tr G = 0 keeps the volume. The cell never
// remaps, so contracting lengths bound the strain (see collapse_strain); the
// Kraynik-Reinelt cells (kraynik_reinelt.hpp) remove that bound.
class AffineDeformation final : public Deformation {
 public:
  AffineDeformation(const Box& initial, const Mat3& gradient_per_rate);
  CellState cell_at(double strain) const override;

 private:
  Box initial_;
  Mat3 g_;
};

// The first strain at which the cell's smallest plane width falls below `min_width`
// (0 if it already is; infinity if it never does before `max_strain`).
double collapse_strain(const Deformation& d, double min_width, double max_strain);

}  // namespace rheodem
