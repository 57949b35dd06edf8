#include "trackstation/core/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace ts::core {
namespace {

RobotProfile unlimited_profile() {
  RobotProfile p;
  p.limits.max_wheel_speed_mps = 100.0;
  p.limits.max_wheel_accel_mps2 = 1e9;
  return p;
}

TEST(WheelDrive, StepResponseIsOverdampedWithAbout100msRiseTime) {
  const RobotProfile p = unlimited_profile();
  EXPECT_DOUBLE_EQ(p.driver.kp_v_per_radps, 5.0);  // the paper's P, I, D
  EXPECT_DOUBLE_EQ(p.driver.ki_v_per_rad, 10.0);
  EXPECT_DOUBLE_EQ(p.driver.kd_v_s_per_rad, 0.0);
  WheelDrive wheel(p.driver, p.limits, p.geometry.wheel_radius_m, p.counts_per_wheel_rev());
  wheel.reset();
  const double setpoint = 5.0, dt = 1.0 / p.driver.inner_rate_hz;
  double t10 = -1, t90 = -1, peak = 0, previous = 0;
  int decreases = 0;
  for (int i = 1; i <= 3000; ++i) {
    wheel.step(setpoint, dt);
    const double y = wheel.speed_radps(), t = i * dt;
    if (t10 < 0 && y >= 0.1 * setpoint) t10 = t;
    if (t90 < 0 && y >= 0.9 * setpoint) t90 = t;
    peak = std::max(peak, y);
    if (y < previous - 1e-3) ++decreases;
    previous = y;
  }
  const double rise = t90 - t10;
  std::printf("wheel speed step 0 -> %.1f rad/s: 10-90%% rise time %.3f s, peak %.4f of the setpoint\n",
              setpoint, rise, peak / setpoint);
  EXPECT_GT(rise, 0.08);
  EXPECT_LT(rise, 0.12);
  EXPECT_LT(peak, setpoint * 1.005);  // no overshoot beyond encoder quantisation
  EXPECT_EQ(decreases, 0);            // monotone: overdamped
  EXPECT_NEAR(wheel.speed_radps(), setpoint, 0.01 * setpoint);
  EXPECT_FALSE(wheel.saturated());
}

TEST(WheelDrive, LimitsSpeedAndAccelerationAndFlagsSaturation) {
  RobotProfile p;
  p.limits.max_wheel_speed_mps = 0.4;   // 5 rad/s at r = 0.08
  p.limits.max_wheel_accel_mps2 = 0.8;  // 10 rad/s^2
  WheelDrive wheel(p.driver, p.limits, 0.08, p.counts_per_wheel_rev());
  wheel.reset();
  wheel.step(50.0, 0.001);
  EXPECT_TRUE(wheel.saturated());  // above the speed limit
  EXPECT_TRUE(wheel.accel_limited());
  EXPECT_NEAR(wheel.limited_setpoint_radps(), 0.01, 1e-12);  // 10 rad/s^2 * 1 ms
  wheel.reset();
  wheel.step(4.0, 0.001);  // reachable speed, but a ramp: not a saturation
  EXPECT_FALSE(wheel.saturated());
  EXPECT_TRUE(wheel.accel_limited());
  for (int i = 0; i < 3000; ++i) wheel.step(50.0, 0.001);
  EXPECT_NEAR(wheel.limited_setpoint_radps(), 5.0, 1e-12);
  EXPECT_NEAR(wheel.speed_radps(), 5.0, 0.05);
}

TEST(WheelDrive, AntiWindupRecoversQuicklyAfterVoltageSaturation) {
  RobotProfile p = unlimited_profile();
  p.driver.supply_v = 6.0;  // 6 V * 2.2 = 13.2 rad/s at most
  WheelDrive wheel(p.driver, p.limits, 0.08, p.counts_per_wheel_rev());
  wheel.reset();
  for (int i = 0; i < 2000; ++i) wheel.step(30.0, 0.001);  // unreachable: saturates for 2 s
  EXPECT_TRUE(wheel.saturated());
  EXPECT_LE(std::abs(wheel.voltage_v()), 6.0);
  // Then a reachable setpoint. Without anti-windup the integral would have grown by about
  // 10 * 17 * 2 = 340 V and would hold the motor at full voltage for seconds.
  for (int i = 0; i < 500; ++i) wheel.step(5.0, 0.001);
  EXPECT_LT(wheel.speed_radps(), 5.5);
  for (int i = 0; i < 2500; ++i) wheel.step(5.0, 0.001);
  EXPECT_NEAR(wheel.speed_radps(), 5.0, 0.05);
}

TEST(RobotPlant, OdometryEqualsGroundTruthWithoutNoiseOrSlip) {
  RobotPlant plant(RobotProfile{}, 1);
  plant.reset(Pose{0.5, -0.5, 0.3});
  for (int k = 0; k < 300; ++k) plant.advance(BodyVelocity{0.2, 0.4 * std::sin(0.05 * k)}, 0.1);
  const Pose odo = plant.measured_pose(), truth = plant.true_pose();
  // Only encoder quantisation separates them: 2 pi r / 60000 = 8.4 um per count.
  EXPECT_NEAR(odo.x_m, truth.x_m, 1e-4);
  EXPECT_NEAR(odo.y_m, truth.y_m, 1e-4);
  EXPECT_NEAR(odo.theta_rad, truth.theta_rad, 1e-4);
  EXPECT_GT(std::hypot(truth.x_m - 0.5, truth.y_m + 0.5), 1.0);  // it did move
}

TEST(RobotPlant, FollowsACommandedArcLikeTheIdealPlantAfterTheTransient) {
  RobotPlant robot(RobotProfile{}, 1);
  IdealPlant ideal(DriveGeometry{});
  robot.reset(Pose{});
  ideal.reset(Pose{});
  for (int k = 0; k < 100; ++k) {
    robot.advance(BodyVelocity{0.2, 0.3}, 0.1);
    ideal.advance(BodyVelocity{0.2, 0.3}, 0.1);
  }
  const WheelSpeeds w = robot.measured_wheel_speeds();
  EXPECT_NEAR(w.left_mps, 0.2 - 0.3 * 0.2, 1e-3);
  EXPECT_NEAR(w.right_mps, 0.2 + 0.3 * 0.2, 1e-3);
  // The robot lags: its wheels ramp up at the 1 m/s^2 limit (0.26 s to reach 0.26 m/s) and the
  // speed loop has a 45 ms time constant; at 0.3 rad/s that is a few hundredths of a radian.
  EXPECT_LT(robot.true_pose().theta_rad, ideal.true_pose().theta_rad);
  EXPECT_NEAR(robot.true_pose().theta_rad, ideal.true_pose().theta_rad, 0.1);
}

TEST(RobotPlant, SlipMakesOdometryOverestimateTravel) {
  RobotProfile p;
  p.disturbances.wheel_slip_fraction = 0.1;
  RobotPlant plant(p, 1);
  plant.reset(Pose{});
  for (int k = 0; k < 100; ++k) plant.advance(BodyVelocity{0.2, 0.0}, 0.1);
  EXPECT_NEAR(plant.true_pose().x_m, 0.9 * plant.measured_pose().x_m, 1e-3);
}

TEST(RobotPlant, SlipWindowAndOneSidedSlipTurnTheRobot) {
  RobotProfile p;
  p.disturbances.wheel_slip_left_extra = 0.2;
  p.disturbances.slip_start_s = 2.0;
  p.disturbances.slip_end_s = 4.0;
  RobotPlant plant(p, 1);
  plant.reset(Pose{});
  for (int k = 0; k < 20; ++k) plant.advance(BodyVelocity{0.2, 0.0}, 0.1);
  EXPECT_NEAR(plant.true_pose().theta_rad, 0.0, 1e-9);  // not yet slipping
  for (int k = 0; k < 40; ++k) plant.advance(BodyVelocity{0.2, 0.0}, 0.1);
  EXPECT_GT(plant.true_pose().theta_rad, 0.1);              // left wheel lost ground: turned left
  EXPECT_NEAR(plant.measured_pose().theta_rad, 0.0, 1e-3);  // the encoders cannot tell
}

TEST(RobotPlant, NoiseIsSeededAndReproducible) {
  RobotProfile p;
  p.disturbances.encoder_noise_counts_std = 20.0;
  auto run = [&](std::uint64_t seed) {
    RobotPlant plant(p, seed);
    plant.reset(Pose{});
    for (int k = 0; k < 50; ++k) plant.advance(BodyVelocity{0.1, 0.2}, 0.1);
    return plant.measured_pose();
  };
  const Pose a = run(42), b = run(42), c = run(43);
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.theta_rad, b.theta_rad);
  EXPECT_NE(a.theta_rad, c.theta_rad);
  // reset() restarts the same random sequence.
  RobotPlant plant(p, 42);
  for (int rep = 0; rep < 2; ++rep) {
    plant.reset(Pose{});
    for (int k = 0; k < 50; ++k) plant.advance(BodyVelocity{0.1, 0.2}, 0.1);
    EXPECT_EQ(plant.measured_pose().theta_rad, a.theta_rad);
  }
}

TEST(RobotPlant, FlagsSaturationWhenCommandedAboveTheWheelLimit) {
  RobotPlant plant(RobotProfile{}, 1);
  plant.reset(Pose{});
  plant.advance(BodyVelocity{0.1, 0.0}, 0.1);
  plant.advance(BodyVelocity{0.1, 0.0}, 0.1);
  EXPECT_FALSE(plant.saturated());
  plant.advance(BodyVelocity{2.0, 0.0}, 0.1);
  EXPECT_TRUE(plant.saturated());
}

TEST(IdealPlant, ExactAndEulerIntegrators) {
  IdealPlant exact(DriveGeometry{}, Integrator::kExact), euler(DriveGeometry{}, Integrator::kEuler);
  exact.reset(Pose{});
  euler.reset(Pose{});
  exact.advance(BodyVelocity{1.0, 1.0}, std::numbers::pi / 2);
  euler.advance(BodyVelocity{1.0, 1.0}, std::numbers::pi / 2);
  EXPECT_NEAR(exact.true_pose().x_m, 1.0, 1e-12);
  EXPECT_NEAR(euler.true_pose().x_m, std::numbers::pi / 2, 1e-12);  // one Euler step goes straight
  EXPECT_NEAR(euler.true_pose().y_m, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(exact.measured_wheel_speeds().right_mps, 1.2);
}

}  // namespace
}  // namespace ts::core
