// The periodic cell: wrapping with the Lees-Edwards velocity remap, minimum image in
// a tilted cell, and the shear deformation law with its tilt remaps.
#include <gtest/gtest.h>

#include <random>

#include "box/box.hpp"
#include "box/deformation.hpp"
#include "state/wrap.hpp"
#include "flow/imposed_flow.hpp"

using namespace rheodem;

TEST(Box, FractionalCoordinatesRoundTripAndTheCellIsCentred) {
  const Box b = Box::triclinic(4, 5, 6, 1.5, -0.7, 0.4);
  EXPECT_NEAR(b.volume(), 120.0, 1e-12);
  const Vec3 x{0.3, -1.2, 2.0};
  const Vec3 back = b.to_cartesian(b.to_fractional(x));
  EXPECT_LT(norm(back - x), 1e-14);
  const Vec3 centre = b.to_fractional({0, 0, 0});
  EXPECT_NEAR(centre.x, 0.5, 1e-15);
  EXPECT_NEAR(centre.y, 0.5, 1e-15);
  EXPECT_NEAR(centre.z, 0.5, 1e-15);
  // Plane widths of the tilted cell: Lz along c, and V / |a x c| along b.
  EXPECT_NEAR(b.plane_width(2), 6.0, 1e-12);
  EXPECT_NEAR(b.plane_width(1), 120.0 / norm(cross(b.vector(2), b.vector(0))), 1e-12);
}

TEST(Box, WrappingShiftsVelocityByTheImposedFlowAcrossTheCell) {
  const double g = 0.3;
  const Box b = Box::triclinic(4, 5, 6, 1.0);
  const ImposedFlow flow = ImposedFlow::simple_shear(g);
  Particles p;
  p.add({0, 2.6, 0}, 0.5, 1, 1.0);   // beyond the top face (y > 2.5)
  p.add({-2.6, 0, 3.2}, 0.5, 1, 1.0);  // beyond the left face and the top in z
  p.velocity[0] = {0.1, 0.2, 0.3};
  p.velocity[1] = {0.4, 0.5, 0.6};
  const WrapReport w = wrap_particles(b, flow.gradient, p);
  EXPECT_EQ(w.moved, 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const Vec3 s = b.to_fractional(p.position[i]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(s[k], 0.0);
      EXPECT_LT(s[k], 1.0);
    }
  }
  // Crossing the y boundary downwards: its image below moves slower by g L_y.
  EXPECT_NEAR(p.velocity[0].x, 0.1 - g * 5.0, 1e-15);
  EXPECT_EQ(p.velocity[0].y, 0.2);
  // Crossing in x or z changes nothing in simple shear.
  EXPECT_EQ(p.velocity[1].x, 0.4);
  EXPECT_LT(norm(p.position[0] - Vec3{-1.0, -2.4, 0}), 1e-14);
}

TEST(Box, MinimumImageIsTheShortestOverAllImagesInATiltedCell) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3, 3);
  const Box b = Box::triclinic(5, 5, 5, 2.4, 1.0, -2.0);
  for (int t = 0; t < 200; ++t) {
    const Vec3 x1{u(rng), u(rng), u(rng)}, x2{u(rng), u(rng), u(rng)};
    const Vec3 mi = b.minimum_image(x1, x2);
    double best = 1e300;
    for (int i = -3; i <= 3; ++i)
      for (int j = -3; j <= 3; ++j)
        for (int k = -3; k <= 3; ++k) best = std::min(best, norm(x1 - x2 - b.shift({i, j, k})));
    EXPECT_NEAR(norm(mi), best, 1e-12);
  }
}

TEST(ShearDeformation, TiltGrowsWithStrainAndIsRemappedPastHalfTheCell) {
  const Box b0 = Box::triclinic(4, 5, 6);
  const ShearDeformation d(b0);
  for (double strain : {0.0, 0.2, 0.39, 0.41, 1.0, 1.3, 7.77}) {
    const Box b = d.box_at(strain);
    const double raw = 5.0 * strain;
    const double xy = b.lattice()(0, 1);
    EXPECT_GE(xy, -2.0);
    EXPECT_LT(xy, 2.0);
    // The remapped cell is the sheared cell less whole lattice vectors a.
    const double k = (raw - xy) / 4.0;
    EXPECT_NEAR(k, std::round(k), 1e-12);
    EXPECT_EQ(d.epoch_at(strain).key[0], std::int64_t(std::round(k)));
    EXPECT_NEAR(b.volume(), b0.volume(), 1e-12 * b0.volume());
  }
  EXPECT_EQ(d.epoch_at(0.39).key[0], 0);
  EXPECT_EQ(d.epoch_at(0.41).key[0], 1);  // tilt 2.05 > L_x/2 = 2
}
