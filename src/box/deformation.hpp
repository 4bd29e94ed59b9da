// How the periodic cell moves with strain. A deformation law maps the strain
// g t to the cell; an integer "epoch" changes whenever the law remaps the cell
// onto an equivalent lattice (so stored image indices become invalid and the
// neighbour list must be rebuilt). New flows add a law here; nothing else in the
// geometry changes.
#pragma once

#include <memory>

#include "box/box.hpp"

namespace rheodem {

class Deformation {
 public:
  virtual ~Deformation() = default;
  // Cell at a given strain (computed from the initial cell, never accumulated).
  virtual Box box_at(double strain) const = 0;
  // Counts remaps of the lattice up to this strain.
  virtual long epoch_at(double strain) const = 0;
};

// Simple shear by a tilted cell, equivalent to Lees-Edwards boundaries:
// L_xy(strain) = L_xy(0) + L_y strain, brought back into [-L_x/2, L_x/2) by
// subtracting whole lattice vectors a (b -> b - k a, an equivalent lattice).
class ShearDeformation final : public Deformation {
 public:
  explicit ShearDeformation(const Box& initial);
  Box box_at(double strain) const override;
  long epoch_at(double strain) const override;

 private:
  double raw_tilt(double strain) const;
  Box initial_;
};

}  // namespace rheodem
