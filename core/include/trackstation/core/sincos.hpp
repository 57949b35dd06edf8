#pragma once
// Sine and cosine of one angle together (one range reduction for both), and sin(x)/x, inline.
//
// Single precision, for the firmware's per-millisecond odometry on the Cortex-M4F (core::OdometryF's arc
// increment needs both of the same heading). newlib's sincosf is sinf then cosf (two range reductions, two
// kernels); sincos_f is one reduction and two short polynomials, all in float (the FPU's precision), about a
// quarter of the cycles.
//
//   reduction  x = k pi/2 + r, |r| <= pi/4 (k the nearest integer to x 2/pi), Cody-Waite with pi/2 in
//              three parts (17 + 17 + 24 bits: k P1 and k P2 are exact for |k| <= 128, x - k P1 too);
//   kernels    the Taylor series of sin r to r^9 and of cos r to r^10 (truncation under 0.05 ulp on
//              |r| <= pi/4); the quadrant k mod 4 swaps and negates them.
//
// Accuracy (tests/core/sincos_test.cpp, against double sin/cos): within 2 ulp for |x| <= 2 pi (the
// odometry's headings are wrapped to [-pi, pi]) and next to the multiples of pi/2, within 3 ulp up to
// kSinCosFastLimitRad (the reduced angle's rounding adds up to 1 ulp); beyond it, and for inf/NaN,
// std::sin and std::cos. sinc_f: 2 ulp on |x| <= pi/4 (the series), 3 beyond.
//
// Double precision, for the station's control step (Eq. 11's rotation, Eq. 13's cos e3, the exact arc of
// Eq. 6): sincos_d and sinc_d, inline, so the step makes no library call (a call costs the kernels plus
// the spills of every live register around it).
//
//   reduction  the same, in double: pi/2 = P1 + P1t, P1 its first 33 bits (k P1 and x - k P1 exact for
//              |k| < 2^20), P1t the next 53; k rounded with the 1.5 * 2^52 shift (no SSE4.1 rounding
//              instruction needed); none on |x| <= pi/4;
//   kernels    the Taylor series of sin r to r^17 and of cos r to r^16, coefficients 1/n! (truncation
//              under 1e-19, far below an ulp, on |r| <= pi/4); cos keeps the rounding error of 1 - r^2/2
//              and adds it back.
//
// Accuracy (tests/core/sincos_test.cpp, against long double sinl/cosl): within 1.5 ulp for |x| <= 1,
// within 2 ulp (1.5 measured) up to kSinCosFastLimitDRad (r's rounding adds to the kernels'); next to the
// multiples of pi/2 (where r cancels) the error is that of r, absolute: under 2e-26 (|k| + 1). Beyond the
// limit, and for inf/NaN, std::sin and std::cos. sinc_d: the series (1.5 ulp) on |x| <= pi/4, sin x / x
// beyond. Pure functions, no state; radians.

#include <cmath>
#include <cstdint>

namespace ts::core {

template <typename Real>
struct SinCosT {
  Real sin{0};
  Real cos{0};
};

namespace detail {
/// sin x and cos x from the kernels' s = sin r, c = cos r, where x = k pi/2 + r: the quadrant k mod 4
/// swaps and negates them.
template <typename Real>
SinCosT<Real> by_quadrant(std::uint32_t k, Real s, Real c) {
  switch (k & 3u) {
    case 0:
      return {s, c};
    case 1:
      return {c, -s};
    case 2:
      return {-s, -c};
    default:
      return {-c, s};
  }
}
}  // namespace detail

/// Below this |x| [rad] sincos_f reduces by itself (128 quarter turns: k P1 stays exact).
inline constexpr float kSinCosFastLimitRad = 201.0f;

namespace detail {
// pi/2 = kPio2Part1 + kPio2Part2 + kPio2Part3 (0x3fc90f80, 0x37354400, 0x2e85a308: pi/2's bits in three
// floats).
inline constexpr float kPio2Part1 = 1.5707855225e+00f;
inline constexpr float kPio2Part2 = 1.0804273188e-05f;
inline constexpr float kPio2Part3 = 6.0770999344e-11f;
inline constexpr float kTwoOverPi = 6.3661977237e-01f;

/// sin r / r - 1 over r^2 = z: -1/3! + z/5! - z^2/7! + z^3/9!.
inline float sin_poly(float z) {
  return -1.6666667163e-01f + z * (8.3333337680e-03f + z * (-1.9841270114e-04f + z * 2.7557319224e-06f));
}
/// (cos r - 1 + r^2/2) over r^4 = z^2: 1/4! - z/6! + z^2/8! - z^3/10!.
inline float cos_poly(float z) {
  return 4.1666667908e-02f + z * (-1.3888889225e-03f + z * (2.4801587642e-05f + z * -2.7557319224e-07f));
}
}  // namespace detail

/// sin x and cos x [x in rad] in single precision, one range reduction for both.
inline SinCosT<float> sincos_f(float x) {
  if (!(std::fabs(x) <= kSinCosFastLimitRad)) return {std::sin(x), std::cos(x)};  // large, inf, NaN
  const float q = x * detail::kTwoOverPi;
  const auto k = static_cast<std::int32_t>(q < 0.0f ? q - 0.5f : q + 0.5f);  // nearest, ties away
  const auto fk = static_cast<float>(k);
  const float r = ((x - fk * detail::kPio2Part1) - fk * detail::kPio2Part2) - fk * detail::kPio2Part3;
  const float z = r * r;
  const float s = r + r * z * detail::sin_poly(z);
  const float c = (1.0f - 0.5f * z) + z * z * detail::cos_poly(z);
  return detail::by_quadrant(static_cast<std::uint32_t>(k), s, c);
}

/// sin(x) / x in single precision (1 at 0), the arc's chord factor.
inline float sinc_f(float x) {
  if (std::fabs(x) <= 0.78539816f) {  // pi/4: the series alone
    const float z = x * x;
    return 1.0f + z * detail::sin_poly(z);
  }
  return sincos_f(x).sin / x;
}

/// Below this |x| [rad] sincos_d reduces by itself (k P1 stays exact far beyond).
inline constexpr double kSinCosFastLimitDRad = 1.0e5;

namespace detail {
inline constexpr double kPio2HiD = 1.57079632673412561417e+00;  // first 33 bits of pi/2
inline constexpr double kPio2LoD = 6.07710050650619224932e-11;  // pi/2 - kPio2HiD
inline constexpr double kTwoOverPiD = 6.36619772367581382433e-01;
inline constexpr double kRoundShiftD = 6755399441055744.0;  // 1.5 * 2^52: (q + it) - it rounds q

// The kernels' polynomials are evaluated in Estrin's scheme (pairs, then powers of z) rather than by
// Horner's rule: the same terms, a chain of dependent operations about half as long.

/// 1/n! (exact integers up to 18! < 2^53, so each quotient is the correctly rounded 1/n!).
constexpr double inverse_factorial(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= i;
  return 1.0 / f;
}

/// sin r - r over r^3, with z = r^2: -1/3! + z/5! - z^2/7! + ... + z^7/17!.
inline double sin_poly_d(double z) {
  constexpr double S1 = -inverse_factorial(3), S2 = inverse_factorial(5), S3 = -inverse_factorial(7),
                   S4 = inverse_factorial(9), S5 = -inverse_factorial(11), S6 = inverse_factorial(13),
                   S7 = -inverse_factorial(15), S8 = inverse_factorial(17);
  const double z2 = z * z;
  const double z4 = z2 * z2;
  return ((S1 + z * S2) + z2 * (S3 + z * S4)) + z4 * ((S5 + z * S6) + z2 * (S7 + z * S8));
}
/// sin r for |r| <= pi/4.
inline double sin_kernel_d(double r) {
  const double z = r * r;
  return r + (r * z) * sin_poly_d(z);
}
/// cos r for |r| <= pi/4: 1 - z/2 + z^2 q(z), q = 1/4! - z/6! + ... + z^6/16!, with the rounding error
/// of 1 - z/2 (exactly (1 - (1 - z/2)) - z/2) added back before the small terms.
inline double cos_kernel_d(double r) {
  constexpr double C1 = inverse_factorial(4), C2 = -inverse_factorial(6), C3 = inverse_factorial(8),
                   C4 = -inverse_factorial(10), C5 = inverse_factorial(12), C6 = -inverse_factorial(14),
                   C7 = inverse_factorial(16);
  const double z = r * r;
  const double z2 = z * z;
  const double z4 = z2 * z2;
  const double q = ((C1 + z * C2) + z2 * (C3 + z * C4)) + z4 * ((C5 + z * C6) + z2 * C7);
  const double hz = 0.5 * z;
  const double one_less = 1.0 - hz;
  return one_less + (((1.0 - one_less) - hz) + z2 * q);
}
}  // namespace detail

/// sin x and cos x [x in rad] in double precision, one range reduction for both.
inline SinCosT<double> sincos_d(double x) {
  const double ax = std::fabs(x);
  if (ax <= 0.78539816339744828) return {detail::sin_kernel_d(x), detail::cos_kernel_d(x)};  // |x| <= pi/4
  if (!(ax <= kSinCosFastLimitDRad)) return {std::sin(x), std::cos(x)};  // large, inf, NaN
  const double kd = (x * detail::kTwoOverPiD + detail::kRoundShiftD) - detail::kRoundShiftD;
  const auto k = static_cast<std::int64_t>(kd);
  const double r = (x - kd * detail::kPio2HiD) - kd * detail::kPio2LoD;
  const double s = detail::sin_kernel_d(r);
  const double c = detail::cos_kernel_d(r);
  return detail::by_quadrant(static_cast<std::uint32_t>(static_cast<std::uint64_t>(k)), s, c);
}

/// sin(x) / x in double precision (1 at 0), the arc's chord factor.
inline double sinc_d(double x) {
  if (std::fabs(x) <= 0.78539816339744828) {  // pi/4: the series alone
    const double z = x * x;
    return 1.0 + z * detail::sin_poly_d(z);
  }
  return sincos_d(x).sin / x;
}

}  // namespace ts::core
