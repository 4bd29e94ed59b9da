#include "box/deformation.hpp"

#include <cmath>
#include <stdexcept>

namespace rheodem {

ShearDeformation::ShearDeformation(const Box& initial) : initial_(initial) {
  const Mat3& h = initial.lattice();
  if (h(1, 0) != 0.0 || h(2, 0) != 0.0 || h(2, 1) != 0.0)
    throw std::invalid_argument("shear deformation needs an upper-triangular cell");
}

double ShearDeformation::raw_tilt(double strain) const {
  const Mat3& h = initial_.lattice();
  return h(0, 1) + h(1, 1) * strain;
}

long ShearDeformation::epoch_at(double strain) const {
  const double lx = initial_.lattice()(0, 0);
  return long(std::floor(raw_tilt(strain) / lx + 0.5));
}

Box ShearDeformation::box_at(double strain) const {
  Mat3 h = initial_.lattice();
  const double lx = h(0, 0);
  h(0, 1) = raw_tilt(strain) - double(epoch_at(strain)) * lx;
  return Box(h);
}

}  // namespace rheodem
