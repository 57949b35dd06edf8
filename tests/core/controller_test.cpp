#include "trackstation/core/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ts::core {
namespace {
constexpr double kPi = std::numbers::pi;

TEST(TrackingError, IsTheWorldErrorRotatedIntoTheRobotFrame) {
  // Robot at the origin facing +y; the reference is 1 m along +x: that is 1 m to the robot's right.
  const TrackingError e = tracking_error(Pose{1, 0, 0}, Pose{0, 0, kPi / 2});
  EXPECT_NEAR(e.e1_m, 0.0, 1e-15);
  EXPECT_NEAR(e.e2_m, -1.0, 1e-15);
  EXPECT_NEAR(e.e3_rad, -kPi / 2, 1e-15);
  const TrackingError ahead = tracking_error(Pose{2, 1, 0.3}, Pose{1, 1, 0});
  EXPECT_DOUBLE_EQ(ahead.e1_m, 1.0);
  EXPECT_DOUBLE_EQ(ahead.e2_m, 0.0);
  EXPECT_DOUBLE_EQ(ahead.e3_rad, 0.3);
}

TEST(TrackingError, HeadingErrorIsWrapped) {
  EXPECT_NEAR(tracking_error(Pose{0, 0, 3 * kPi / 2}, Pose{0, 0, 0}).e3_rad, -kPi / 2, 1e-12);
  EXPECT_NEAR(tracking_error(Pose{0, 0, -kPi}, Pose{0, 0, 0}).e3_rad, kPi, 1e-12);
  EXPECT_NEAR(tracking_error(Pose{0, 0, 0.1}, Pose{0, 0, 4 * kPi}).e3_rad, 0.1, 1e-12);
}

TEST(TrackingLaw, ZeroErrorGivesTheFeedforward) {
  const BodyVelocity u = linear_tracking_law(0.2, 0.3, TrackingError{}, Gains{0.8, 3.0, 0.8});
  EXPECT_DOUBLE_EQ(u.v_mps, 0.2);
  EXPECT_DOUBLE_EQ(u.omega_radps, 0.3);
}

TEST(TrackingLaw, FollowsEqs13And17) {
  const TrackingError e{0.1, -0.2, 0.05};
  const Gains k{0.8, 3.0, 0.8};
  const BodyVelocity u = linear_tracking_law(0.1, 0.0, e, k);
  EXPECT_DOUBLE_EQ(u.v_mps, 0.1 * std::cos(0.05) + 0.8 * 0.1);
  EXPECT_DOUBLE_EQ(u.omega_radps, 0.0 + 3.0 * -0.2 + 0.8 * 0.05);
  // Reverse driving: sign(u_r1) flips the lateral term only.
  const BodyVelocity r = linear_tracking_law(-0.1, 0.0, e, k);
  EXPECT_DOUBLE_EQ(r.v_mps, -0.1 * std::cos(0.05) + 0.8 * 0.1);
  EXPECT_DOUBLE_EQ(r.omega_radps, -3.0 * -0.2 + 0.8 * 0.05);
  // Turning in place (u_r1 = 0): no lateral term.
  EXPECT_DOUBLE_EQ(linear_tracking_law(0.0, 0.5, e, k).omega_radps, 0.5 + 0.8 * 0.05);
}

TEST(Gains, Table1KnownAnswers) {
  // Table 1: zeta = 0.2, wn = 2.0, g = 30 -> k1 = k3 = 2 zeta wn = 0.8, k2 = g |v_r| = 3.0 at 0.1 m/s.
  const FixedGains table1;
  EXPECT_DOUBLE_EQ(table1.k1, 0.8);
  EXPECT_DOUBLE_EQ(table1.k2, 3.0);
  EXPECT_DOUBLE_EQ(table1.k3, 0.8);
  EXPECT_NEAR(2 * 0.2 * 2.0, table1.k1, 1e-15);
  EXPECT_NEAR(30.0 * 0.1, table1.k2, 1e-15);
  const ScheduledGains sched;
  EXPECT_DOUBLE_EQ(sched.zeta, 0.2);
  EXPECT_DOUBLE_EQ(sched.g, 30.0);
}

TEST(Gains, ScheduledGainsFollowEqs21And22) {
  // On the square's straight legs (v_r = 0.1, w_r = 0): wn = sqrt(30 * 0.01) = 0.5477 rad/s.
  EXPECT_NEAR(natural_frequency(0.1, 0.0, 30.0), 0.547722557505, 1e-12);
  const Gains k = gains_at(ScheduledGains{0.2, 30.0}, 0.1, 0.0);
  EXPECT_NEAR(k.k1, 2 * 0.2 * 0.547722557505, 1e-12);
  EXPECT_DOUBLE_EQ(k.k1, k.k3);
  EXPECT_NEAR(k.k2, 3.0, 1e-12);
  const Gains reverse = gains_at(ScheduledGains{0.2, 30.0}, -0.1, 0.3);
  EXPECT_NEAR(reverse.k2, 3.0, 1e-12);  // g |u_r1|
  EXPECT_NEAR(reverse.k1, 2 * 0.2 * std::sqrt(0.09 + 0.3), 1e-12);
  const Gains fixed = gains_at(FixedGains{1, 2, 3}, 0.5, 0.5);
  EXPECT_EQ(fixed.k1, 1);
  EXPECT_EQ(fixed.k2, 2);
  EXPECT_EQ(fixed.k3, 3);
}

TEST(LinearTrackingController, StepReportsErrorGainsAndCommand) {
  LinearTrackingController c(ScheduledGains{0.2, 30.0});
  EXPECT_EQ(c.name(), "linear");
  const ReferenceSample ref{0.0, 1.0, 0.0, 0.0, 0.1, 0.0};
  const ControlOutput out = c.step(ref, Pose{0.9, 0.05, 0.0}, 0.1);
  EXPECT_NEAR(out.error.e1_m, 0.1, 1e-15);
  EXPECT_NEAR(out.error.e2_m, -0.05, 1e-15);
  EXPECT_NEAR(out.gains.k2, 3.0, 1e-12);
  const BodyVelocity expected = linear_tracking_law(0.1, 0.0, out.error, out.gains);
  EXPECT_DOUBLE_EQ(out.command.v_mps, expected.v_mps);
  EXPECT_DOUBLE_EQ(out.command.omega_radps, expected.omega_radps);
}

TEST(TrackingLaw, SinglePrecisionMatchesDouble) {
  const auto ef = tracking_error(PoseT<float>{1.0f, 0.5f, 0.3f}, PoseT<float>{0.9f, 0.4f, 0.1f});
  const auto ed = tracking_error(Pose{1.0, 0.5, 0.3}, Pose{0.9, 0.4, 0.1});
  EXPECT_NEAR(ef.e1_m, ed.e1_m, 1e-6);
  EXPECT_NEAR(ef.e2_m, ed.e2_m, 1e-6);
  const auto uf = linear_tracking_law(0.1f, 0.2f, ef, scheduled_gains(0.2f, 30.0f, 0.1f, 0.2f));
  const auto ud = linear_tracking_law(0.1, 0.2, ed, scheduled_gains(0.2, 30.0, 0.1, 0.2));
  EXPECT_NEAR(uf.v_mps, ud.v_mps, 1e-6);
  EXPECT_NEAR(uf.omega_radps, ud.omega_radps, 1e-6);
}

}  // namespace
}  // namespace ts::core
