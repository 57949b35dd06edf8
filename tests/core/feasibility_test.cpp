#include "trackstation/core/feasibility.hpp"

#include <gtest/gtest.h>

#include "trackstation/fixtures/paper_paths.hpp"

namespace ts::core {
namespace {

TEST(Feasibility, PaperSquareFitsThePaperRobotAndHasThreeHeadingJumps) {
  const FeasibilityReport r = check_feasibility(testing::paper_square(), DriveGeometry{}, RobotLimits{});
  EXPECT_TRUE(r.feasible());
  ASSERT_EQ(r.heading_jumps.size(), 3u);
  EXPECT_NEAR(r.heading_jumps[0].t_s, 20.0, 1e-9);
  EXPECT_NEAR(r.heading_jumps[2].delta_rad, testing::kPi / 2, 1e-12);
  EXPECT_NEAR(r.summary.duration_s, 80.0, 1e-9);
  EXPECT_NEAR(r.summary.path_length_m, 8.0 - 3 * 0.0, 0.01);
  EXPECT_DOUBLE_EQ(r.summary.max_abs_v_mps, 0.1);
}

TEST(Feasibility, ArcWheelSpeedOverTheLimitGivesIntervalsWithTheirPeaks) {
  // Row 2 of the arcs: 0.2 + 0.30 * 0.4 / 2 = 0.26 m/s on the right wheel from 15 s until 27 s;
  // row 4: 0.2 + 0.287 * 0.2 = 0.2574 m/s from 36 s to the end.
  RobotLimits limits;
  limits.max_wheel_speed_mps = 0.25;
  limits.max_wheel_accel_mps2 = 100.0;
  const FeasibilityReport r = check_feasibility(testing::paper_arcs(), DriveGeometry{}, limits);
  ASSERT_EQ(r.violations.size(), 2u);
  const Violation& v = r.violations[0];
  EXPECT_EQ(v.kind, LimitKind::kRightWheelSpeed);
  EXPECT_NEAR(v.t_start_s, 15.0, 1e-9);
  EXPECT_NEAR(v.t_end_s, 26.9, 1e-9);
  EXPECT_NEAR(v.peak, 0.26, 1e-12);
  EXPECT_NEAR(v.excess(), 0.01, 1e-12);
  EXPECT_EQ(r.violations[1].kind, LimitKind::kRightWheelSpeed);
  EXPECT_NEAR(r.violations[1].t_start_s, 36.0, 1e-9);
  EXPECT_NEAR(r.violations[1].t_end_s, 47.2, 1e-9);
  EXPECT_NEAR(r.violations[1].peak, 0.2574, 1e-12);
}

TEST(Feasibility, AccelerationStepsAtRowChanges) {
  // 0.025 -> 0.30 rad/s at 15 s: each wheel changes by 0.275 * 0.2 = 0.055 m/s in 0.1 s = 0.55 m/s^2.
  RobotLimits limits;
  limits.max_wheel_accel_mps2 = 0.5;
  const FeasibilityReport r = check_feasibility(testing::paper_arcs(), DriveGeometry{}, limits);
  // Left and right at 15 s, 27 s (0.30 -> -0.14: 0.88 m/s^2) and 36 s (-0.14 -> 0.287: 0.854 m/s^2).
  ASSERT_EQ(r.violations.size(), 6u);
  EXPECT_EQ(r.violations[0].kind, LimitKind::kLeftWheelAccel);
  EXPECT_NEAR(r.violations[0].t_start_s, 14.9, 1e-9);
  EXPECT_NEAR(r.violations[0].t_end_s, 15.0, 1e-9);
  EXPECT_NEAR(r.violations[0].peak, 0.55, 1e-9);
  EXPECT_NEAR(r.violations[2].peak, 0.88, 1e-9);
  EXPECT_NEAR(r.violations[4].peak, 0.854, 1e-9);
  EXPECT_NEAR(r.violations[4].t_end_s, 36.0, 1e-9);
  EXPECT_FALSE(r.feasible());
}

TEST(Feasibility, TooSlowARobotViolatesEverywhere) {
  RobotLimits limits;
  limits.max_wheel_speed_mps = 0.05;
  const FeasibilityReport r = check_feasibility(testing::paper_square(), DriveGeometry{}, limits);
  ASSERT_EQ(r.violations.size(), 2u);
  EXPECT_NEAR(r.violations[0].t_start_s, 0.0, 1e-12);
  EXPECT_NEAR(r.violations[0].t_end_s, 80.0, 1e-9);
  EXPECT_STREQ(to_string(r.violations[1].kind), "right wheel speed");
}

}  // namespace
}  // namespace ts::core
