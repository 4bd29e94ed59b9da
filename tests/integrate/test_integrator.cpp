// The integrator's passes with the matrices the flows give applied in their sparse shape
// (core/sparse_mat3.hpp) must give exactly what the full 3x3 products give.
#include <gtest/gtest.h>

#include <random>

#include "box/matrix_exponential.hpp"
#include "core/sparse_mat3.hpp"
#include "flow/imposed_flow.hpp"
#include "integrate/velocity_verlet.hpp"

namespace rheodem {
namespace {

Particles random_particles(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  Particles p;
  for (int i = 0; i < n; ++i) {
    p.add({u(rng), u(rng), u(rng)}, i % 2 ? 0.7 : 0.5, i % 2 ? 2 : 1, 1.0);
    p.velocity[i] = {u(rng), u(rng), u(rng)};
    p.angular_velocity[i] = {u(rng), u(rng), u(rng)};
    p.force[i] = {u(rng), u(rng), u(rng)};
    p.torque[i] = {u(rng), u(rng), u(rng)};
  }
  return p;
}

void expect_same(const Particles& a, const Particles& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.position[i], b.position[i]) << i;
    EXPECT_EQ(a.velocity[i], b.velocity[i]) << i;
    EXPECT_EQ(a.angular_velocity[i], b.angular_velocity[i]) << i;
  }
}

TEST(SparseMat3, DiagonalPlusXYIsTheFullProductForTheFlowsMatrices) {
  const double dt = 1.3e-3;
  std::vector<Mat3> shaped;
  for (const ImposedFlow& f : {ImposedFlow::simple_shear(0.7), ImposedFlow::simple_shear(-0.7),
                               ImposedFlow::planar(0.4), ImposedFlow::uniaxial(0.4), ImposedFlow::biaxial(0.4)}) {
    shaped.push_back(f.gradient);
    shaped.push_back(matrix_exponential(dt * f.gradient));
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (const Mat3& m : shaped) {
    ASSERT_TRUE(is_diagonal_plus_xy(m));
    const DiagonalPlusXY s(m);
    for (int k = 0; k < 100; ++k) {
      const Vec3 v{u(rng), u(rng), u(rng)};
      EXPECT_EQ(s * v, m * v);
    }
  }
  // Any other entry off the diagonal makes the matrix general.
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      if (a == b || (a == 0 && b == 1)) continue;
      Mat3 m = ImposedFlow::simple_shear(0.7).gradient;
      m(a, b) = 0.1;
      EXPECT_FALSE(is_diagonal_plus_xy(m)) << a << b;
    }
}

TEST(VelocityVerlet, KickAndDriftInTheSparseShapeEqualTheFullProductsBitForBit) {
  const double dt = 2e-3;
  const Vec3 x0{0.3, -0.2, 0.1};
  Mat3 general = ImposedFlow::simple_shear(0.5).gradient;
  general(1, 0) = 0.2;  // not of the sparse shape: both paths are the full product
  for (const Mat3& g : {ImposedFlow::simple_shear(0.5).gradient, ImposedFlow::uniaxial(0.5).gradient,
                        ImposedFlow::planar(-0.5).gradient, general}) {
    const Mat3 step = matrix_exponential(dt * g);
    // (67: where the CPU has AVX2 the sparse passes take four particles at a time in
    // lanes, and the last three one at a time.)
    for (int n : {64, 67}) {
      Particles shaped = random_particles(n, 7), full = shaped;
      kick(shaped, 0.5 * dt, g, x0);
      drift(shaped, dt, g, step, x0);
      kick(shaped, 0.5 * dt, g, x0);
      detail::kick(full, 0.5 * dt, g, x0);
      detail::drift(full, dt, g, g, step, x0);
      detail::kick(full, 0.5 * dt, g, x0);
      expect_same(shaped, full);
      // And the passes did move the particles (the comparison is not of untouched copies).
      EXPECT_NE(shaped.position[0], random_particles(n, 7).position[0]);
      EXPECT_NE(shaped.position[n - 1], random_particles(n, 7).position[n - 1]);
    }
  }
}

// The single pass the simulation uses between steps (the last half-kick of one step, the
// first of the next, then the drift) gives what the three passes give, bit for bit, in the
// lanes, for the last particles one at a time, and for a gradient of no sparse shape.
TEST(VelocityVerlet, KickKickDriftInOnePassEqualsTheThreePassesBitForBit) {
  const double dt = 2e-3;
  const Vec3 x0{0.3, -0.2, 0.1};
  Mat3 general = ImposedFlow::simple_shear(0.5).gradient;
  general(1, 0) = 0.2;
  for (const Mat3& g : {ImposedFlow::simple_shear(0.5).gradient, ImposedFlow::uniaxial(0.5).gradient,
                        ImposedFlow::planar(-0.5).gradient, general}) {
    const Mat3 step = matrix_exponential(dt * g);
    for (int n : {64, 67}) {
      Particles one = random_particles(n, 11), three = one;
      kick_kick_drift(one, 0.5 * dt, dt, g, step, x0);
      kick(three, 0.5 * dt, g, x0);
      kick(three, 0.5 * dt, g, x0);
      drift(three, dt, g, step, x0);
      expect_same(one, three);
      EXPECT_NE(one.velocity[n - 1], random_particles(n, 11).velocity[n - 1]);
      EXPECT_NE(one.position[n - 1], random_particles(n, 11).position[n - 1]);
    }
  }
}

}  // namespace
}  // namespace rheodem
