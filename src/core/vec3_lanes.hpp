// Four Vec3 in SIMD lanes (AVX, four doubles per register): lane s of x, y, z is the
// s-th vector. The pair loop evaluates four pairs' laws at once with it, through the
// same templates as the scalar law (forces/lubrication.hpp), so each lane does the
// scalar code's operations in its order. AVX's additions, multiplications, divisions and
// square roots round per lane exactly as the scalar instructions do: code compiled for
// "avx2" alone (the integrator's passes, the rebuild test, the pair loop's geometry) gives
// the scalar code's results bit for bit. The pair loop's law stages are compiled for
// "avx2,fma": their multiply-adds are fused (faster; bench/LOG.md), so they agree with the
// scalar laws of the generic build to rounding, not to the bit (forces/interactions.hpp).
//
// The arithmetic below is written with GCC's vector operators, which compile to AVX in
// the functions that include AVX in their target (the pair loop's lane stage) and into
// which they are inlined; the loads and stores that move four Vec3 between memory and
// lanes are AVX functions themselves. Nothing here may be called from code compiled
// for another target: every function is inlined into the AVX stage.
#pragma once

#include <immintrin.h>

#include <cstdint>

#include "core/vec3.hpp"

namespace rheodem {

// Four doubles (the type of __m256d without its may_alias attribute, which template
// arguments drop).
using Lanes = double __attribute__((vector_size(32)));

// Whether this CPU runs the lanes' code (AVX2; checked once), and the fused multiply-adds
// of the pair loop's lanes (every CPU with AVX2 so far also has FMA).
inline bool cpu_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
inline bool cpu_has_fma() {
  static const bool has = __builtin_cpu_supports("fma");
  return has;
}

// What comparing lanes gives: all bits set in the lanes where the comparison holds.
using LanesMask = decltype(Lanes{} < Lanes{});

struct Vec3Lanes {
  Lanes x, y, z;
};

[[gnu::always_inline]] inline Vec3Lanes operator+(const Vec3Lanes& a, const Vec3Lanes& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
[[gnu::always_inline]] inline Vec3Lanes operator-(const Vec3Lanes& a, const Vec3Lanes& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
[[gnu::always_inline]] inline Vec3Lanes operator*(const Lanes& s, const Vec3Lanes& a) {
  return {s * a.x, s * a.y, s * a.z};
}
[[gnu::always_inline]] inline Vec3Lanes operator*(double s, const Vec3Lanes& a) {
  return {s * a.x, s * a.y, s * a.z};
}
// As Vec3's dot, norm2 and cross, term by term in the same order.
[[gnu::always_inline]] inline Lanes dot(const Vec3Lanes& a, const Vec3Lanes& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
[[gnu::always_inline]] inline Lanes norm2(const Vec3Lanes& a) { return dot(a, a); }
[[gnu::always_inline]] inline Vec3Lanes cross(const Vec3Lanes& a, const Vec3Lanes& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// a in the lanes where m is set, else b.
[[gnu::always_inline]] inline Vec3Lanes select(const LanesMask& m, const Vec3Lanes& a, const Vec3Lanes& b) {
  return {m ? a.x : b.x, m ? a.y : b.y, m ? a.z : b.z};
}

// Bit s set where lane s of m is.
[[gnu::target("avx2"), gnu::always_inline]] inline int lane_bits(const LanesMask& m) {
  return _mm256_movemask_pd(_mm256_castsi256_pd(__m256i(m)));
}

// Four doubles from p[0..3] (any alignment).
[[gnu::target("avx2"), gnu::always_inline]] inline Lanes load_lanes(const double* p) { return _mm256_loadu_pd(p); }
[[gnu::target("avx2"), gnu::always_inline]] inline Lanes broadcast_lanes(double v) { return _mm256_set1_pd(v); }
[[gnu::target("avx2"), gnu::always_inline]] inline Vec3Lanes broadcast_lanes(const Vec3& v) {
  return {broadcast_lanes(v.x), broadcast_lanes(v.y), broadcast_lanes(v.z)};
}

// *a, *b, *c, *d into lanes 0..3 (a transposing load: x and y of two vectors per
// 128-bit load, z two by two).
[[gnu::target("avx2"), gnu::always_inline]] inline Vec3Lanes load_lanes(const Vec3* a, const Vec3* b,
                                                                        const Vec3* c, const Vec3* d) {
  const __m256d ac = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&a->x)), _mm_loadu_pd(&c->x), 1);
  const __m256d bd = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&b->x)), _mm_loadu_pd(&d->x), 1);
  const __m128d zab = _mm_loadh_pd(_mm_load_sd(&a->z), &b->z);
  const __m128d zcd = _mm_loadh_pd(_mm_load_sd(&c->z), &d->z);
  return {_mm256_unpacklo_pd(ac, bd), _mm256_unpackhi_pd(ac, bd),
          _mm256_insertf128_pd(_mm256_castpd128_pd256(zab), zcd, 1)};
}

// v into p[0..3] (any alignment).
[[gnu::target("avx2"), gnu::always_inline]] inline void store_lanes(double* p, const Lanes& v) {
  _mm256_storeu_pd(p, v);
}

// The lanes of v rearranged by a permutation of its eight 32-bit halves (two per double).
[[gnu::target("avx2"), gnu::always_inline]] inline Lanes permute_halves(const Lanes& v, const std::int32_t* halves) {
  const __m256i order = _mm256_load_si256(reinterpret_cast<const __m256i*>(halves));
  return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), order));
}

// base + lane[s] into p[s], s = 0..3.
[[gnu::target("avx2"), gnu::always_inline]] inline void store_lane_numbers(int* p, int base,
                                                                           const std::int32_t* lane) {
  const __m128i numbers = _mm_add_epi32(_mm_set1_epi32(base), _mm_load_si128(reinterpret_cast<const __m128i*>(lane)));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(p), numbers);
}

// Lanes 0..3 of v into *a, *b, *c, *d.
[[gnu::target("avx2"), gnu::always_inline]] inline void store_lanes(const Vec3Lanes& v, Vec3* a, Vec3* b, Vec3* c,
                                                                    Vec3* d) {
  const __m256d xy_ac = _mm256_unpacklo_pd(v.x, v.y);  // ax ay cx cy
  const __m256d xy_bd = _mm256_unpackhi_pd(v.x, v.y);  // bx by dx dy
  _mm_storeu_pd(&a->x, _mm256_castpd256_pd128(xy_ac));
  _mm_storeu_pd(&c->x, _mm256_extractf128_pd(xy_ac, 1));
  _mm_storeu_pd(&b->x, _mm256_castpd256_pd128(xy_bd));
  _mm_storeu_pd(&d->x, _mm256_extractf128_pd(xy_bd, 1));
  const __m128d zab = _mm256_castpd256_pd128(v.z), zcd = _mm256_extractf128_pd(v.z, 1);
  _mm_store_sd(&a->z, zab);
  _mm_storeh_pd(&b->z, zab);
  _mm_store_sd(&c->z, zcd);
  _mm_storeh_pd(&d->z, zcd);
}

// Members m..m+3 (four consecutive doubles) of four records, one record per lane:
// lanes[k] holds member m + k of *a, *b, *c, *d (a 4x4 transpose).
[[gnu::target("avx2"), gnu::always_inline]] inline void load_lanes_transposed(const double* a, const double* b,
                                                                              const double* c, const double* d,
                                                                              Lanes lanes[4]) {
  const __m256d ra = _mm256_loadu_pd(a), rb = _mm256_loadu_pd(b), rc = _mm256_loadu_pd(c), rd = _mm256_loadu_pd(d);
  const __m256d ab02 = _mm256_unpacklo_pd(ra, rb);  // a0 b0 a2 b2
  const __m256d ab13 = _mm256_unpackhi_pd(ra, rb);  // a1 b1 a3 b3
  const __m256d cd02 = _mm256_unpacklo_pd(rc, rd);
  const __m256d cd13 = _mm256_unpackhi_pd(rc, rd);
  lanes[0] = _mm256_permute2f128_pd(ab02, cd02, 0x20);
  lanes[1] = _mm256_permute2f128_pd(ab13, cd13, 0x20);
  lanes[2] = _mm256_permute2f128_pd(ab02, cd02, 0x31);
  lanes[3] = _mm256_permute2f128_pd(ab13, cd13, 0x31);
}

}  // namespace rheodem

