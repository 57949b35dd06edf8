// core::sincos_f and core::sinc_f (single precision, one range reduction) against the double library,
// then core::sincos_d and core::sinc_d (double precision) against long double: a range around
// [-pi/4, pi/4] at a stride, a dense sweep to the fast limit, the neighbourhoods of the multiples of
// pi/2 (where the reduction cancels), and the fallbacks.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>

#include "trackstation/core/sincos.hpp"

namespace ts::core {
namespace {

/// |got - want| in units of the float spacing at want (want rounded to float first).
double ulp_error(float got, double want) {
  const auto w = static_cast<float>(want);
  const double spacing = std::nextafter(std::fabs(w), std::numeric_limits<float>::infinity()) - std::fabs(w);
  return std::fabs(static_cast<double>(got) - want) / spacing;
}

struct Worst {
  double sin_ulp = 0, cos_ulp = 0;
  float sin_at = 0, cos_at = 0;
  void check(float x) {
    const SinCosT<float> sc = sincos_f(x);
    const double es = ulp_error(sc.sin, std::sin(static_cast<double>(x)));
    const double ec = ulp_error(sc.cos, std::cos(static_cast<double>(x)));
    if (es > sin_ulp) sin_ulp = es, sin_at = x;
    if (ec > cos_ulp) cos_ulp = ec, cos_at = x;
  }
};

TEST(SinCosF, WithinTwoUlpOnTheKernelRange) {
  // |x| <= 1 (the kernels alone up to pi/4, the first reduction beyond): 4096 floats of every binade
  // from 2^-40 up, both signs.
  Worst w;
  for (int e = -40; e < 0; ++e) {
    const float lo = std::ldexp(1.0f, e);
    for (int i = 0; i < 4096; ++i) {
      const float x = lo + lo * static_cast<float>(i) / 4096.0f;
      w.check(x);
      w.check(-x);
    }
  }
  w.check(1.0f);
  w.check(-1.0f);
  EXPECT_LE(w.sin_ulp, 2.0) << "worst sin at x = " << w.sin_at;
  EXPECT_LE(w.cos_ulp, 2.0) << "worst cos at x = " << w.cos_at;
}

/// The worst errors of a sweep of n + 1 points over [-limit, limit].
Worst sweep(float limit, int n) {
  Worst w;
  for (int i = 0; i <= n; ++i) w.check(static_cast<float>((-1.0 + 2.0 * i / n) * limit));
  return w;
}

TEST(SinCosF, WithinTwoUlpOverAFullTurnEitherWay) {
  // The odometry's headings: wrapped to [-pi, pi], plus half an increment.
  const Worst w = sweep(static_cast<float>(2.0 * std::numbers::pi), 1'000'000);
  EXPECT_LE(w.sin_ulp, 2.0) << "worst sin at x = " << w.sin_at;
  EXPECT_LE(w.cos_ulp, 2.0) << "worst cos at x = " << w.cos_at;
}

TEST(SinCosF, WithinThreeUlpToTheFastLimit) {
  // Farther out the reduced angle's own rounding (up to 1 ulp of r) adds to the kernels'.
  const Worst w = sweep(kSinCosFastLimitRad, 2'000'000);
  EXPECT_LE(w.sin_ulp, 3.0) << "worst sin at x = " << w.sin_at;
  EXPECT_LE(w.cos_ulp, 3.0) << "worst cos at x = " << w.cos_at;
}

TEST(SinCosF, WithinTwoUlpNextToMultiplesOfHalfPi) {
  // Where x - k pi/2 cancels: the zeros of sin and cos, 50 floats either side of each multiple.
  Worst w;
  for (int k = -128; k <= 128; ++k) {
    const auto centre = static_cast<float>(k * std::numbers::pi / 2.0);
    if (std::fabs(centre) > kSinCosFastLimitRad) continue;
    float x = centre;
    for (int i = 0; i < 50; ++i) x = std::nextafter(x, -1000.0f);
    for (int i = 0; i < 101; ++i, x = std::nextafter(x, 1000.0f)) w.check(x);
  }
  EXPECT_LE(w.sin_ulp, 2.0) << "worst sin at x = " << w.sin_at;
  EXPECT_LE(w.cos_ulp, 2.0) << "worst cos at x = " << w.cos_at;
}

TEST(SinCosF, ExactAtZeroAndSignsByQuadrant) {
  EXPECT_EQ(sincos_f(0.0f).sin, 0.0f);
  EXPECT_EQ(sincos_f(0.0f).cos, 1.0f);
  const float q = static_cast<float>(std::numbers::pi / 4.0);
  for (int k = -8; k <= 8; ++k) {
    const float x = static_cast<float>(k) * 2.0f * q + q;  // the middle of each quadrant
    const SinCosT<float> sc = sincos_f(x);
    EXPECT_EQ(std::signbit(sc.sin), std::sin(static_cast<double>(x)) < 0) << "x = " << x;
    EXPECT_EQ(std::signbit(sc.cos), std::cos(static_cast<double>(x)) < 0) << "x = " << x;
  }
}

TEST(SinCosF, BeyondTheLimitAndNonFiniteFallBackToTheLibrary) {
  for (const float x : {kSinCosFastLimitRad * 1.5f, -1.0e6f, 3.0e30f}) {
    EXPECT_EQ(sincos_f(x).sin, std::sin(x)) << "x = " << x;
    EXPECT_EQ(sincos_f(x).cos, std::cos(x)) << "x = " << x;
  }
  EXPECT_TRUE(std::isnan(sincos_f(std::numeric_limits<float>::quiet_NaN()).sin));
  EXPECT_TRUE(std::isnan(sincos_f(std::numeric_limits<float>::infinity()).cos));
}

TEST(SincF, WithinTwoUlpOnTheSeriesThreeBeyondAndOneAtZero) {
  EXPECT_EQ(sinc_f(0.0f), 1.0f);
  double worst_series = 0, worst_quotient = 0;
  float series_at = 0, quotient_at = 0;
  for (int i = -200000; i <= 200000; ++i) {
    const float x = static_cast<float>(i) * 1.0e-5f;  // |x| <= 2: the series, then sin x / x
    if (x == 0.0f) continue;
    const double want = std::sin(static_cast<double>(x)) / static_cast<double>(x);
    const double e = ulp_error(sinc_f(x), want);
    if (std::fabs(x) <= 0.78539816f) {
      if (e > worst_series) worst_series = e, series_at = x;
    } else if (e > worst_quotient) {
      worst_quotient = e, quotient_at = x;
    }
  }
  EXPECT_LE(worst_series, 2.0) << "worst at x = " << series_at;
  EXPECT_LE(worst_quotient, 3.0) << "worst at x = " << quotient_at;
}

// ---------------------------------------------------------------------------------------------
// core::sincos_d and core::sinc_d (double precision) against long double sinl/cosl (64-bit significand:
// the reference's own error is under 0.001 ulp of a double).

/// |got - want| in units of the double spacing at want (want rounded to double first).
double ulp_error_d(double got, long double want) {
  const auto w = static_cast<double>(want);
  const double spacing = std::nextafter(std::fabs(w), std::numeric_limits<double>::infinity()) - std::fabs(w);
  return static_cast<double>(std::fabs(static_cast<long double>(got) - want) / spacing);
}

struct WorstD {
  double sin_ulp = 0, cos_ulp = 0;
  double sin_at = 0, cos_at = 0;
  void check(double x) {
    const SinCosT<double> sc = sincos_d(x);
    const long double xl = x;
    const double es = ulp_error_d(sc.sin, std::sin(xl));
    const double ec = ulp_error_d(sc.cos, std::cos(xl));
    if (es > sin_ulp) sin_ulp = es, sin_at = x;
    if (ec > cos_ulp) cos_ulp = ec, cos_at = x;
  }
};

TEST(SinCosD, WithinOneAndAHalfUlpOnTheKernelRange) {
  // |x| <= 1 (the kernels alone up to pi/4, the reduction beyond): 2048 doubles of every binade from
  // 2^-40 up, both signs.
  WorstD w;
  for (int e = -40; e < 0; ++e) {
    const double lo = std::ldexp(1.0, e);
    for (int i = 0; i < 2048; ++i) {
      const double x = lo + lo * static_cast<double>(i) / 2048.0;
      w.check(x);
      w.check(-x);
    }
  }
  EXPECT_LE(w.sin_ulp, 1.5) << "worst sin at x = " << w.sin_at;
  EXPECT_LE(w.cos_ulp, 1.5) << "worst cos at x = " << w.cos_at;
}

TEST(SinCosD, WithinTwoUlpToTheFastLimit) {
  // Headings of a long run are not wrapped: a dense sweep over a few turns, a coarse one to the limit.
  WorstD w;
  const int n = 1'000'000;
  for (int i = 0; i <= n; ++i) w.check((-1.0 + 2.0 * i / n) * 20.0);
  for (int i = 0; i <= n; ++i) w.check((-1.0 + 2.0 * i / n) * kSinCosFastLimitDRad);
  EXPECT_LE(w.sin_ulp, 2.0) << "worst sin at x = " << w.sin_at;
  EXPECT_LE(w.cos_ulp, 2.0) << "worst cos at x = " << w.cos_at;
  std::printf("[ sincos_d] worst %.3f ulp (sin, x = %.17g), %.3f ulp (cos, x = %.17g)\n", w.sin_ulp, w.sin_at,
              w.cos_ulp, w.cos_at);
}

TEST(SinCosD, TinyAbsoluteErrorNextToMultiplesOfHalfPi) {
  // Where x - k pi/2 cancels the result is as accurate as r: absolute, not relative, accuracy, the error
  // of k (pi/2 - P1t) growing with k; divided by |k| + 1 here.
  double worst = 0, at = 0;
  for (int k = -64; k <= 64; ++k) {
    double x = static_cast<double>(k * std::numbers::pi_v<long double> / 2);
    for (int i = 0; i < 20; ++i) x = std::nextafter(x, -1e9);
    for (int i = 0; i < 41; ++i, x = std::nextafter(x, 1e9)) {
      const SinCosT<double> sc = sincos_d(x);
      const long double xl = x;
      const double e =
          static_cast<double>(std::max(std::fabs(sc.sin - std::sin(xl)), std::fabs(sc.cos - std::cos(xl)))) /
          (std::abs(k) + 1);
      if (e > worst) worst = e, at = x;
    }
  }
  EXPECT_LE(worst, 2e-26) << "worst at x = " << at;
}

TEST(SinCosD, ExactAtZeroAndSignsByQuadrant) {
  EXPECT_EQ(sincos_d(0.0).sin, 0.0);
  EXPECT_EQ(sincos_d(0.0).cos, 1.0);
  const double q = std::numbers::pi / 4.0;
  for (int k = -8; k <= 8; ++k) {
    const double x = k * 2.0 * q + q;  // the middle of each quadrant
    const SinCosT<double> sc = sincos_d(x);
    EXPECT_EQ(std::signbit(sc.sin), std::sin(x) < 0) << "x = " << x;
    EXPECT_EQ(std::signbit(sc.cos), std::cos(x) < 0) << "x = " << x;
  }
}

TEST(SinCosD, BeyondTheLimitAndNonFiniteFallBackToTheLibrary) {
  for (const double x : {kSinCosFastLimitDRad * 1.5, -1.0e9, 3.0e300}) {
    EXPECT_EQ(sincos_d(x).sin, std::sin(x)) << "x = " << x;
    EXPECT_EQ(sincos_d(x).cos, std::cos(x)) << "x = " << x;
  }
  EXPECT_TRUE(std::isnan(sincos_d(std::numeric_limits<double>::quiet_NaN()).sin));
  EXPECT_TRUE(std::isnan(sincos_d(std::numeric_limits<double>::infinity()).cos));
}

TEST(SincD, WithinOneAndAHalfUlpOnTheSeriesTwoBeyondAndOneAtZero) {
  EXPECT_EQ(sinc_d(0.0), 1.0);
  double worst_series = 0, worst_quotient = 0;
  double series_at = 0, quotient_at = 0;
  for (int i = -200000; i <= 200000; ++i) {
    const double x = i * 1.0e-5;  // |x| <= 2: the series, then sin x / x
    if (x == 0.0) continue;
    const long double xl = x;
    const double e = ulp_error_d(sinc_d(x), std::sin(xl) / xl);
    if (std::fabs(x) <= std::numbers::pi / 4) {
      if (e > worst_series) worst_series = e, series_at = x;
    } else if (e > worst_quotient) {
      worst_quotient = e, quotient_at = x;
    }
  }
  for (int e = -60; e < -10; ++e) {  // small arcs: 1 - x^2/6 and beyond
    const double x = std::ldexp(1.3, e);
    EXPECT_LE(ulp_error_d(sinc_d(x), std::sin(static_cast<long double>(x)) / x), 1.0) << "x = " << x;
  }
  EXPECT_LE(worst_series, 1.5) << "worst at x = " << series_at;
  EXPECT_LE(worst_quotient, 2.0) << "worst at x = " << quotient_at;
}

}  // namespace
}  // namespace ts::core
