#include "trackstation/core/kinematics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "trackstation/core/angles.hpp"

namespace ts::core {
namespace {
constexpr double kPi = std::numbers::pi;

TEST(Kinematics, WheelSpeedsFromBodyFollowEqs1And2) {
  const WheelSpeeds w = wheel_speeds_from_body(BodyVelocity{0.1, 0.5}, 0.4);
  EXPECT_DOUBLE_EQ(w.left_mps, 0.1 - 0.5 * 0.4 / 2);
  EXPECT_DOUBLE_EQ(w.right_mps, 0.1 + 0.5 * 0.4 / 2);
}

TEST(Kinematics, BodyFromWheelSpeedsFollowEqs3And4) {
  const BodyVelocity b = body_from_wheel_speeds(WheelSpeeds{0.2, 0.6}, 0.4);
  EXPECT_DOUBLE_EQ(b.v_mps, 0.4);
  EXPECT_DOUBLE_EQ(b.omega_radps, 1.0);
}

TEST(Kinematics, InverseOfForwardIsIdentity) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 1000; ++i) {
    const BodyVelocity b{u(rng), u(rng)};
    const double L = 0.1 + std::abs(u(rng));
    const BodyVelocity back = body_from_wheel_speeds(wheel_speeds_from_body(b, L), L);
    EXPECT_NEAR(back.v_mps, b.v_mps, 1e-12);
    EXPECT_NEAR(back.omega_radps, b.omega_radps, 1e-12);
  }
}

TEST(Kinematics, SinglePrecisionVariantAgrees) {
  const auto wf = wheel_speeds_from_body(BodyVelocityT<float>{0.1f, 0.5f}, 0.4f);
  EXPECT_NEAR(wf.left_mps, 0.0f, 1e-7f);
  EXPECT_NEAR(wf.right_mps, 0.2f, 1e-7f);
}

TEST(Kinematics, WheelAngularSpeedUsesRadius) {
  EXPECT_DOUBLE_EQ(wheel_radps_from_mps(0.08, 0.08), 1.0);
  EXPECT_DOUBLE_EQ(wheel_mps_from_radps(2.0, 0.08), 0.16);
}

TEST(Kinematics, PoseDerivativeIsEq6) {
  const Pose d = pose_derivative(Pose{1, 2, kPi / 3}, BodyVelocity{2.0, 0.7});
  EXPECT_DOUBLE_EQ(d.x_m, 2.0 * std::cos(kPi / 3));
  EXPECT_DOUBLE_EQ(d.y_m, 2.0 * std::sin(kPi / 3));
  EXPECT_DOUBLE_EQ(d.theta_rad, 0.7);
}

TEST(Kinematics, ExactIntegrationOfQuarterCircle) {
  const Pose p = integrate_exact(Pose{0, 0, 0}, BodyVelocity{1.0, 1.0}, kPi / 2);
  EXPECT_NEAR(p.x_m, 1.0, 1e-12);
  EXPECT_NEAR(p.y_m, 1.0, 1e-12);
  EXPECT_NEAR(p.theta_rad, kPi / 2, 1e-12);
}

TEST(Kinematics, ExactIntegrationOfStraightLineAndTinyOmega) {
  const Pose s = integrate_exact(Pose{1, 1, kPi / 4}, BodyVelocity{2.0, 0.0}, 0.5);
  EXPECT_NEAR(s.x_m, 1 + std::cos(kPi / 4), 1e-12);
  EXPECT_NEAR(s.y_m, 1 + std::sin(kPi / 4), 1e-12);
  // Near omega = 0 the series branch agrees with the closed form.
  const double w = 1e-5;
  const Pose a = integrate_exact(Pose{0, 0, 0}, BodyVelocity{1.0, w}, 1.0);
  EXPECT_NEAR(a.x_m, std::sin(w) / w, 1e-14);
  EXPECT_NEAR(a.y_m, 2 * std::sin(w / 2) * std::sin(w / 2) / w,
              1e-14);  // (1 - cos w) / w without cancellation
}

TEST(Kinematics, ExactIncrementMatchesTheDirectArcFormulaEverywhere) {
  // The double increment takes the heading's sine and cosine by angle addition (sincos.hpp): against the
  // direct formula ds sinc(dtheta/2) (cos, sin)(theta + dtheta/2) in long double, over headings of
  // several turns either way (unwrapped, as a long run's), arcs of either sense up to a half turn a
  // step, both directions.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> theta(-30.0, 30.0), v(-1.0, 1.0), w(-15.0, 15.0);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double th = theta(rng);
    const BodyVelocity body{v(rng), i % 4 == 0 ? w(rng) * 1e-6 : w(rng)};
    const double dt = 0.1;
    const Pose d = arc_increment(th, body, dt);
    const long double half = static_cast<long double>(body.omega_radps) * dt / 2;
    const long double sinc = half == 0 ? 1.0L : std::sin(half) / half;
    const long double chord = static_cast<long double>(body.v_mps) * dt * sinc;
    const long double heading = th + half;
    worst = std::max({worst, static_cast<double>(std::fabs(d.x_m - chord * std::cos(heading))),
                      static_cast<double>(std::fabs(d.y_m - chord * std::sin(heading)))});
    EXPECT_DOUBLE_EQ(d.theta_rad, body.omega_radps * dt);
  }
  EXPECT_LE(worst, 1e-16);  // chords of at most 0.1 m: a few ulp
}

TEST(Kinematics, EulerConvergesToExactAsStepShrinks) {
  const BodyVelocity cmd{0.3, 0.8};
  const Pose exact = integrate_exact(Pose{0, 0, 0}, cmd, 2.0);
  double previous = 1e9;
  for (int steps : {10, 100, 1000}) {
    Pose p{0, 0, 0};
    for (int i = 0; i < steps; ++i) p = integrate_euler(p, cmd, 2.0 / steps);
    const double err = std::hypot(p.x_m - exact.x_m, p.y_m - exact.y_m);
    EXPECT_LT(err, previous / 5.0);  // first order: 10x smaller steps, ~10x smaller error
    previous = err;
  }
}

TEST(Angles, WrapToPiEdgeCases) {
  EXPECT_DOUBLE_EQ(wrap_to_pi(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_to_pi(kPi), kPi);   // the interval is closed at +pi
  EXPECT_DOUBLE_EQ(wrap_to_pi(-kPi), kPi);  // ... and open at -pi
  EXPECT_NEAR(wrap_to_pi(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_to_pi(-3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_to_pi(2 * kPi), 0.0, 1e-12);
  EXPECT_NEAR(wrap_to_pi(-kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_to_pi(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_to_pi(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_to_pi(std::nextafter(-kPi, 0.0)), std::nextafter(-kPi, 0.0), 0.0);
  const double big = wrap_to_pi(1e6);
  EXPECT_GT(big, -kPi);
  EXPECT_LE(big, kPi);
  EXPECT_NEAR(std::remainder(big - 1e6, 2 * kPi), 0.0, 1e-9);
  EXPECT_FLOAT_EQ(wrap_to_pi(-static_cast<float>(kPi)), static_cast<float>(kPi));
}

TEST(Angles, SignOfZeroIsZero) {
  EXPECT_EQ(sign_of(0.0), 0.0);
  EXPECT_EQ(sign_of(-0.1), -1.0);
  EXPECT_EQ(sign_of(2.0), 1.0);
}

}  // namespace
}  // namespace ts::core
