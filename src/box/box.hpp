// The periodic cell: a parallelepiped spanned by the columns of H (lattice
// vectors a, b, c), centred on the origin. All geometry (wrapping, images,
// widths between lattice planes) goes through this one type; how the cell moves in
// time is a separate deformation law (see deformation.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "core/vec3.hpp"

namespace rheodem {

using Image = std::array<std::int32_t, 3>;  // integer lattice translation

class Box {
 public:
  Box() : Box(Mat3::identity()) {}
  explicit Box(const Mat3& lattice);

  // Orthogonal box Lx x Ly x Lz with tilt factors (LAMMPS convention:
  // a = (Lx,0,0), b = (xy,Ly,0), c = (xz,yz,Lz)).
  static Box triclinic(double lx, double ly, double lz, double xy = 0.0, double xz = 0.0,
                       double yz = 0.0);

  const Mat3& lattice() const { return h_; }
  const Mat3& inverse_lattice() const { return h_inv_; }
  Vec3 vector(int k) const { return {h_(0, k), h_(1, k), h_(2, k)}; }
  double volume() const { return volume_; }

  // Lowest corner of the cell: the cell is origin + H [0,1)^3, centred on 0.
  Vec3 origin() const { return origin_; }

  Vec3 to_fractional(const Vec3& x) const { return h_inv_ * (x - origin_); }
  Vec3 to_cartesian(const Vec3& s) const { return h_ * s + origin_; }

  // Translation by an integer lattice vector.
  Vec3 shift(const Image& n) const {
    return h_ * Vec3{double(n[0]), double(n[1]), double(n[2])};
  }

  // The image m such that x - shift(m) lies in the cell (fractional coordinates in [0,1)).
  Image image_of(const Vec3& x) const;

  // Distance between the two lattice planes spanned by the other two vectors.
  double plane_width(int k) const;

  // Minimum-image separation x1 - x2 (exact when the separation is shorter than
  // half the smallest plane width).
  Vec3 minimum_image(const Vec3& x1, const Vec3& x2) const;

 private:
  Mat3 h_;
  Mat3 h_inv_;
  Vec3 origin_;
  double volume_;
};

// "10 x 10 x 4" for an orthogonal cell; otherwise the lattice vectors' lengths and the
// thinnest plane width (for messages).
std::string describe_cell(const Box& b);

}  // namespace rheodem
