// The natural logarithm as a template over the number type S: a double, or four doubles
// in SIMD lanes (core/vec3_lanes.hpp), with the same operations on every lane, so the
// pair loop gets the same bits from any CPU (libm's log picks its code by the CPU it runs
// on); where the lanes fuse multiply-adds (the pair loop's), to rounding the scalar's. The algorithm of fdlibm's e_log.c (Sun Microsystems,
// 1993: "Permission to use, copy, modify, and distribute this software is freely
// granted, provided that this notice is preserved"), error below 1 ulp, with its branches
// taken as selects and without the special cases: x must be positive, finite and normal
// (the lubrication law's xi is at least h_min over the mean radius).
//
// x = 2^k (1 + f) with sqrt(2)/2 < 1 + f < sqrt(2); s = f / (2 + f);
// log(1 + f) = f - s (f - R(z)) with z = s^2 and R a minimax polynomial in z (degree 7).
#pragma once

#include <bit>
#include <cstdint>
#include <type_traits>

namespace rheodem {

namespace detail {
// The integers that share a number's bits: std::int64_t for a double, a vector of them
// for lanes; unsigned for the shifts (SSE/AVX2 have logical 64-bit shifts only).
template <class S, bool = std::is_floating_point_v<S>>
struct LogBits {
  using Unsigned = std::uint64_t;
  using Signed = std::int64_t;
};
template <class S>
struct LogBits<S, false> {
  typedef std::uint64_t Unsigned __attribute__((vector_size(sizeof(S))));
  typedef std::int64_t Signed __attribute__((vector_size(sizeof(S))));
};

// The integer k (|k| < 2^51) as a double: 1.5 2^52 + k has k in its low mantissa bits.
template <class S, class Bits>
[[gnu::always_inline]] inline S integer_as_double(const Bits& k) {
  if constexpr (std::is_floating_point_v<S>) {
    return S(std::bit_cast<std::int64_t>(k));
  } else {
    return std::bit_cast<S>(k + 0x4338000000000000ULL) - 6755399441055744.0;
  }
}
}  // namespace detail

template <class S>
[[gnu::always_inline]] inline S natural_log(const S& x) {
  using Unsigned = typename detail::LogBits<S>::Unsigned;
  using Signed = typename detail::LogBits<S>::Signed;
  constexpr double ln2_hi = 6.93147180369123816490e-01;  // 3fe62e42 fee00000
  constexpr double ln2_lo = 1.90821492927058770002e-10;  // 3dea39ef 35793c76
  constexpr double Lg1 = 6.666666666666735130e-01;       // 3FE55555 55555593
  constexpr double Lg2 = 3.999999999940941908e-01;       // 3FD99999 9997FA04
  constexpr double Lg3 = 2.857142874366239149e-01;       // 3FD24924 94229359
  constexpr double Lg4 = 2.222219843214978396e-01;       // 3FCC71C5 1D8E78AF
  constexpr double Lg5 = 1.818357216161805012e-01;       // 3FC74664 96CB03DE
  constexpr double Lg6 = 1.531383769920937332e-01;       // 3FC39A09 D078C69F
  constexpr double Lg7 = 1.479819860511658591e-01;       // 3FC2F112 DF3E5244

  const Unsigned bits = std::bit_cast<Unsigned>(x);
  const Unsigned high = bits >> 32;  // x > 0: the sign bit is clear
  const Unsigned low = bits & 0xffffffffULL;
  const Unsigned hx = high & 0x000fffffULL;
  const Unsigned i = (hx + 0x95f64ULL) & 0x100000ULL;  // 1 + f is x's mantissa or half of it
  const Unsigned k = (high >> 20) - 1023ULL + (i >> 20);
  const S f = std::bit_cast<S>(((hx | (i ^ 0x3ff00000ULL)) << 32) | low) - 1.0;
  const S s = f / (2.0 + f);
  const S dk = detail::integer_as_double<S>(k);
  const S z = s * s;
  const S w = z * z;
  const S t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
  const S t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
  const S R = t2 + t1;
  const S hfsq = 0.5 * f * f;
  // Where 1 + f is far from 1 (fdlibm's test on the high word) the form with f^2 / 2.
  const auto far_from_one = std::bit_cast<Signed>((hx - 0x6147aULL) | (0x6b851ULL - hx)) > 0;
  const S with_hfsq = dk * ln2_hi - ((hfsq - (s * (hfsq + R) + dk * ln2_lo)) - f);
  const S without = dk * ln2_hi - ((s * (f - R) - dk * ln2_lo) - f);
  return far_from_one ? with_hfsq : without;
}

}  // namespace rheodem
