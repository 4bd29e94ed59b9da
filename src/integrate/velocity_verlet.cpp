#include "integrate/velocity_verlet.hpp"

#include "core/parallel.hpp"
#include "core/vec3_lanes.hpp"

namespace rheodem::detail {
namespace {

// Particles i..i+3 of an array into lanes, and back.
[[gnu::target("avx2"), gnu::always_inline]] inline Vec3Lanes load4(const std::vector<Vec3>& v, int i) {
  return load_lanes(&v[i], &v[i + 1], &v[i + 2], &v[i + 3]);
}
[[gnu::target("avx2"), gnu::always_inline]] inline void store4(const Vec3Lanes& l, std::vector<Vec3>& v, int i) {
  store_lanes(l, &v[i], &v[i + 1], &v[i + 2], &v[i + 3]);
}

// The passes' loops are worksharing loops, run by every thread of the team of
// in_parallel (core/parallel.hpp), or by one thread outside any parallel region.
[[gnu::target("avx2")]] void kick_groups(Particles& p, int groups, double dt, const DiagonalPlusXY& gamma,
                                         const Vec3& x0) {
  const Vec3Lanes x0l = broadcast_lanes(x0);
#pragma omp for schedule(static)
  for (int b = 0; b < groups; ++b) {
    const int i = 4 * b;
    Vec3Lanes U = load4(p.velocity, i), W = load4(p.angular_velocity, i);
    kick_one(load4(p.position, i), U, load4(p.force, i), W, load4(p.torque, i), load_lanes(&p.mass[i]),
             load_lanes(&p.inertia[i]), dt, gamma, x0l);
    store4(U, p.velocity, i);
    store4(W, p.angular_velocity, i);
  }
}

[[gnu::target("avx2")]] void drift_groups(Particles& p, int groups, double dt, const DiagonalPlusXY& gamma_from,
                                          const DiagonalPlusXY& gamma_to, const DiagonalPlusXY& step, const Vec3& x0) {
  const Vec3Lanes x0l = broadcast_lanes(x0);
#pragma omp for schedule(static)
  for (int b = 0; b < groups; ++b) {
    const int i = 4 * b;
    Vec3Lanes x = load4(p.position, i), U = load4(p.velocity, i);
    drift_one(x, U, dt, gamma_from, gamma_to, step, x0l);
    store4(x, p.position, i);
    store4(U, p.velocity, i);
  }
}

[[gnu::target("avx2")]] void kick_kick_drift_groups(Particles& p, int groups, double half, double dt,
                                                    const DiagonalPlusXY& gamma, const DiagonalPlusXY& step,
                                                    const Vec3& x0) {
  const Vec3Lanes x0l = broadcast_lanes(x0);
#pragma omp for schedule(static)
  for (int b = 0; b < groups; ++b) {
    const int i = 4 * b;
    Vec3Lanes x = load4(p.position, i), U = load4(p.velocity, i), W = load4(p.angular_velocity, i);
    const Vec3Lanes F = load4(p.force, i), T = load4(p.torque, i);
    const Lanes m = load_lanes(&p.mass[i]), I = load_lanes(&p.inertia[i]);
    kick_one(x, U, F, W, T, m, I, half, gamma, x0l);
    kick_one(x, U, F, W, T, m, I, half, gamma, x0l);
    drift_one(x, U, dt, gamma, gamma, step, x0l);
    store4(x, p.position, i);
    store4(U, p.velocity, i);
    store4(W, p.angular_velocity, i);
  }
}

}  // namespace

// The first 4 (n / 4) particles four at a time in lanes (groups(g): a worksharing loop over
// g groups of four), the last n % 4 one at a time (tail(begin, end)); false (nothing done)
// where the CPU lacks AVX2.
template <class Groups, class Tail>
bool lanes_then_tail(int n, Groups&& groups, Tail&& tail) {
  if (!cpu_has_avx2()) return false;
  const int g = n / 4;
  in_parallel([&] { groups(g); });
  tail(4 * g, n);
  return true;
}

bool kick_kick_drift_in_lanes(Particles& p, double half, double dt, const DiagonalPlusXY& gamma,
                              const DiagonalPlusXY& step, const Vec3& x0) {
  return lanes_then_tail(
      int(p.size()), [&](int g) { kick_kick_drift_groups(p, g, half, dt, gamma, step, x0); },
      [&](int begin, int end) { kick_kick_drift_range(p, begin, end, half, dt, gamma, step, x0); });
}

bool kick_in_lanes(Particles& p, double dt, const DiagonalPlusXY& gamma, const Vec3& x0) {
  return lanes_then_tail(
      int(p.size()), [&](int g) { kick_groups(p, g, dt, gamma, x0); },
      [&](int begin, int end) { kick_range(p, begin, end, dt, gamma, x0); });
}

bool drift_in_lanes(Particles& p, double dt, const DiagonalPlusXY& gamma_from, const DiagonalPlusXY& gamma_to,
                    const DiagonalPlusXY& step, const Vec3& x0) {
  return lanes_then_tail(
      int(p.size()), [&](int g) { drift_groups(p, g, dt, gamma_from, gamma_to, step, x0); },
      [&](int begin, int end) { drift_range(p, begin, end, dt, gamma_from, gamma_to, step, x0); });
}

}  // namespace rheodem::detail
