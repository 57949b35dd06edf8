// The wheel-level robot plant against an oracle written straight from the model (docs/robot-profile.md):
// every inner step computes its limits, decays (std::exp), encoder speed (two divisions) and count
// (std::floor) afresh, and integrates truth and odometry with integrate_exact and core::Odometry. The
// plant keeps what does not change with the step, reads the count without floor's call and carries the
// headings' cosine and sine (core::ArcPose); the wheels must agree bit for bit, the poses to 1e-9.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "trackstation/core/odometry.hpp"
#include "trackstation/core/plant.hpp"

namespace ts::core {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// One wheel's driver and motor, every quantity computed at every step.
struct OracleWheel {
  MotorDriverParams driver;
  RobotLimits limits;
  double radius_m;
  double counts_per_rev;
  double speed = 0, angle = 0, integral = 0, filtered = 0, prev_error = 0, limited = 0;
  std::int64_t last_count = 0;
  bool saturated = false;

  std::int64_t count() const {
    return static_cast<std::int64_t>(std::floor(angle / kTwoPi * counts_per_rev));
  }
  void step(double setpoint, double dt) {
    saturated = false;
    const double max_speed = limits.max_wheel_speed_mps / radius_m;
    const double max_delta = limits.max_wheel_accel_mps2 / radius_m * dt;
    double target = std::clamp(setpoint, -max_speed, max_speed);
    if (target != setpoint) saturated = true;
    const double delta = target - limited;
    if (std::abs(delta) > max_delta) target = limited + std::copysign(max_delta, delta);
    limited = target;
    const std::int64_t c = count();
    const double raw = static_cast<double>(c - last_count) * 2.0 * std::numbers::pi / counts_per_rev / dt;
    last_count = c;
    const double tau_f = driver.speed_filter_time_constant_s;
    filtered += (tau_f > 0.0 ? 1.0 - std::exp(-dt / tau_f) : 1.0) * (raw - filtered);
    const double error = limited - filtered;
    const double derivative = (error - prev_error) / dt;
    prev_error = error;
    const double integral_next = integral + driver.ki_v_per_rad * error * dt;
    double u = driver.kp_v_per_radps * error + integral_next + driver.kd_v_s_per_rad * derivative;
    if (std::abs(u) > driver.supply_v) {
      saturated = true;
      if ((u > 0) != (error > 0)) integral = integral_next;
      u = std::clamp(driver.kp_v_per_radps * error + integral + driver.kd_v_s_per_rad * derivative,
                     -driver.supply_v, driver.supply_v);
    } else {
      integral = integral_next;
    }
    const double tau = driver.motor_time_constant_s;
    const double w_inf = driver.motor_gain_radps_per_v * u;
    const double decay = std::exp(-dt / tau);
    angle += w_inf * dt + (speed - w_inf) * tau * (1.0 - decay);
    speed = w_inf + (speed - w_inf) * decay;
  }
};

OracleWheel oracle_wheel(const RobotProfile& p) {
  return OracleWheel{p.driver, p.limits, p.geometry.wheel_radius_m, p.counts_per_wheel_rev()};
}

void expect_same_wheel(const WheelDrive& w, const OracleWheel& o, int step) {
  ASSERT_EQ(w.angle_rad(), o.angle) << "step " << step;
  ASSERT_EQ(w.speed_radps(), o.speed) << "step " << step;
  ASSERT_EQ(w.estimated_speed_radps(), o.filtered) << "step " << step;
  ASSERT_EQ(w.limited_setpoint_radps(), o.limited) << "step " << step;
  ASSERT_EQ(w.encoder_count(), o.count()) << "step " << step;
  ASSERT_EQ(w.saturated(), o.saturated) << "step " << step;
}

/// Random setpoints, each held for a while, at a step that changes now and then.
void drive_both(RobotProfile p, std::uint64_t seed) {
  WheelDrive wheel(p.driver, p.limits, p.geometry.wheel_radius_m, p.counts_per_wheel_rev());
  wheel.reset();
  OracleWheel oracle = oracle_wheel(p);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> setpoint(-12.0, 12.0);
  const double steps_s[] = {0.001, 0.001, 0.0005, 0.002, 0.001};
  double sp = 0.0, dt = 0.001;
  for (int i = 0; i < 60000; ++i) {
    if (i % 250 == 0) sp = setpoint(rng);
    if (i % 7000 == 0) dt = steps_s[(i / 7000) % 5];
    wheel.step(sp, dt);
    oracle.step(sp, dt);
    expect_same_wheel(wheel, oracle, i);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(WheelDriveOracle, EqualsTheModelBitForBitWhileTheStepChanges) {
  drive_both(RobotProfile{}, 1);
}

TEST(WheelDriveOracle, EqualsTheModelWithADerivativeGainAndVoltageSaturation) {
  RobotProfile p;
  p.driver.kd_v_s_per_rad = 0.002;
  p.driver.supply_v = 8.0;
  p.limits.max_wheel_accel_mps2 = 50.0;
  drive_both(p, 2);
}

TEST(WheelDriveOracle, EqualsTheModelForLargeCountDifferencesPerStep) {
  // 600,000 counts per wheel turn: up to 1,400 counts per millisecond, past the kept encoder speeds.
  RobotProfile p;
  p.encoder.counts_per_motor_rev = 20000;
  p.limits.max_wheel_speed_mps = 1.2;
  drive_both(p, 3);
}

TEST(WheelDriveOracle, EqualsTheModelWhenTheStepChangesInItsLastBitsEveryStep) {
  // The runner's periods are differences of sample times: 0.1 s give inner steps that differ in their
  // last bits from one period to the next. The raw speeds kept for one step length must not be used at
  // another, also for a count difference met at both.
  const RobotProfile p;
  WheelDrive wheel(p.driver, p.limits, p.geometry.wheel_radius_m, p.counts_per_wheel_rev());
  wheel.reset();
  OracleWheel oracle = oracle_wheel(p);
  const double steps_s[] = {0.001, std::nextafter(0.001, 1.0), std::nextafter(0.001, 0.0),
                            0.001 * (1 + 4e-16), 0.00099};
  double sp = 0.0;
  for (int i = 0; i < 20000; ++i) {
    if (i % 500 == 0) sp = 6.0 * std::sin(0.01 * i);
    const double dt = steps_s[(i * 7 + i / 3) % 5];
    wheel.step(sp, dt);
    oracle.step(sp, dt);
    expect_same_wheel(wheel, oracle, i);
    if (HasFatalFailure()) return;
  }
}

/// The robot from oracle wheels, integrate_exact for the truth and core::Odometry for the odometry.
struct OracleRobot {
  RobotProfile p;
  OracleWheel left, right;
  Odometry odometry;
  Pose truth;
  std::mt19937_64 rng;
  std::normal_distribution<double> noise{0.0, 1.0};
  std::int64_t left_reading = 0, right_reading = 0;
  double time_s = 0;

  OracleRobot(const RobotProfile& profile, std::uint64_t seed, const Pose& start)
      : p(profile),
        left(oracle_wheel(profile)),
        right(oracle_wheel(profile)),
        odometry(profile.geometry, profile.counts_per_wheel_rev()),
        truth(start),
        rng(seed) {
    odometry.reset(start);
  }
  std::int64_t reading(const OracleWheel& w) {
    const double std_counts = p.disturbances.encoder_noise_counts_std;
    if (std_counts <= 0.0) return w.count();
    return w.count() + static_cast<std::int64_t>(std::llround(std_counts * noise(rng)));
  }
  void advance(const BodyVelocity& command, double dt_s) {
    const DriveGeometry& g = p.geometry;
    const DisturbanceParams& d = p.disturbances;
    const WheelSpeeds set = wheel_speeds_from_body(command, g.wheel_base_m);
    const int steps = std::max(1, static_cast<int>(std::lround(dt_s * p.driver.inner_rate_hz)));
    for (int i = 0; i < steps; ++i) {
      const double l0 = left.angle, r0 = right.angle;
      left.step(set.left_mps / g.wheel_radius_m, dt_s / steps);
      right.step(set.right_mps / g.wheel_radius_m, dt_s / steps);
      const bool slipping = time_s >= d.slip_start_s && time_s < d.slip_end_s;
      const double slip = slipping ? d.wheel_slip_fraction : 0.0;
      const double slip_left =
          slipping ? std::min(1.0, d.wheel_slip_fraction + d.wheel_slip_left_extra) : 0.0;
      const double dl = (left.angle - l0) * g.wheel_radius_m * (1.0 - slip_left);
      const double dr = (right.angle - r0) * g.wheel_radius_m * (1.0 - slip);
      truth = integrate_exact(truth, BodyVelocity{(dl + dr) / 2.0, (dr - dl) / g.wheel_base_m}, 1.0);
      const std::int64_t lr = reading(left), rr = reading(right);
      odometry.update(static_cast<double>(lr - left_reading), static_cast<double>(rr - right_reading));
      left_reading = lr;
      right_reading = rr;
      time_s += dt_s / steps;
    }
  }
};

void expect_near_pose(const Pose& a, const Pose& b, double tolerance, int period, const char* what) {
  EXPECT_NEAR(a.x_m, b.x_m, tolerance) << what << " period " << period;
  EXPECT_NEAR(a.y_m, b.y_m, tolerance) << what << " period " << period;
  EXPECT_NEAR(a.theta_rad, b.theta_rad, tolerance) << what << " period " << period;
}

TEST(RobotPlantOracle, FollowsTheModelWithSlipAndNoise) {
  RobotProfile p;
  p.disturbances.encoder_noise_counts_std = 5.0;
  p.disturbances.wheel_slip_fraction = 0.1;
  p.disturbances.wheel_slip_left_extra = 0.05;
  p.disturbances.slip_start_s = 5.0;
  p.disturbances.slip_end_s = 15.0;
  const Pose start{0.5, -0.5, 0.3};
  RobotPlant plant(p, 9);
  plant.reset(start);
  OracleRobot oracle(p, 9, start);
  // 30 s at Ts = 0.1 s, and a few long periods (300 inner steps) on the way.
  for (int k = 0; k < 300; ++k) {
    const BodyVelocity command{0.25 * std::cos(0.03 * k), 0.6 * std::sin(0.05 * k)};
    const double dt = k % 50 == 49 ? 0.3 : 0.1;
    plant.advance(command, dt);
    oracle.advance(command, dt);
    expect_near_pose(plant.true_pose(), oracle.truth, 1e-9, k, "truth");
    expect_near_pose(plant.measured_pose(), oracle.odometry.pose(), 1e-9, k, "odometry");
    if (HasFailure()) return;
  }
}

/// The firmware's host backend steps RobotBody 1 ms at a time; RobotPlant runs whole periods (the
/// wheels a few steps ahead of the truth's and the odometry's arcs). Both must be the same robot, bit
/// for bit, over 60 periods with a turn and some periods of 250 inner steps (more than one chunk).
void expect_steps_are_plant_periods(const RobotProfile& p, double turn_radps = 0.4) {
  RobotPlant plant(p, 4);
  RobotBody body(p, 4);
  ArcOdometry odometry(p.geometry, p.counts_per_wheel_rev());
  plant.reset(Pose{});
  body.reset(Pose{});
  odometry.reset(Pose{});
  for (int k = 0; k < 60; ++k) {
    const BodyVelocity command{0.2, k < 30 ? turn_radps : -0.75 * turn_radps};
    const double dt = k % 10 == 9 ? 0.25 : 0.1;
    plant.advance(command, dt);
    const WheelSpeeds set = wheel_speeds_from_body(command, p.geometry.wheel_base_m);
    const int steps = std::max(1, static_cast<int>(std::lround(dt * p.driver.inner_rate_hz)));
    bool saturated = false;  // in any step of the period
    for (int i = 0; i < steps; ++i) {
      const std::int64_t l0 = body.left_reading(), r0 = body.right_reading();
      body.step(set.left_mps / p.geometry.wheel_radius_m, set.right_mps / p.geometry.wheel_radius_m,
                dt / steps);
      odometry.update(static_cast<double>(body.left_reading() - l0),
                      static_cast<double>(body.right_reading() - r0));
      saturated = saturated || body.saturated();
    }
    ASSERT_EQ(plant.true_pose().x_m, body.true_pose().x_m) << k;
    ASSERT_EQ(plant.true_pose().y_m, body.true_pose().y_m) << k;
    ASSERT_EQ(plant.true_pose().theta_rad, body.true_pose().theta_rad) << k;
    ASSERT_EQ(plant.measured_pose().x_m, odometry.pose().x_m) << k;
    ASSERT_EQ(plant.measured_pose().y_m, odometry.pose().y_m) << k;
    ASSERT_EQ(plant.measured_pose().theta_rad, odometry.pose().theta_rad) << k;
    ASSERT_EQ(plant.time_s(), body.time_s()) << k;
    ASSERT_EQ(plant.saturated(), saturated) << k;
  }
}

TEST(RobotBody, StepAndRobotPlantsPeriodsAreTheSameRobot) {
  RobotProfile p;
  p.disturbances.encoder_noise_counts_std = 3.0;
  p.disturbances.wheel_slip_fraction = 0.05;
  expect_steps_are_plant_periods(p);
}

TEST(RobotBody, StepAndRobotPlantsPeriodsAreTheSameRobotWithoutDisturbances) {
  expect_steps_are_plant_periods(RobotProfile{});
}

TEST(RobotBody, StepAndRobotPlantsPeriodsAreTheSameRobotWhenSlipStartsAndEndsWithinAPeriod) {
  RobotProfile p;
  p.disturbances.wheel_slip_fraction = 0.2;
  p.disturbances.wheel_slip_left_extra = 0.1;
  p.disturbances.slip_start_s = 2.0505;  // inside the 21st period
  p.disturbances.slip_end_s = 3.4015;
  expect_steps_are_plant_periods(p);
}

TEST(RobotBody, StepAndRobotPlantsPeriodsAreTheSameRobotWithADerivativeGain) {
  RobotProfile p;
  p.driver.kd_v_s_per_rad = 0.02;
  expect_steps_are_plant_periods(p);
}

TEST(RobotBody, StepAndRobotPlantsPeriodsAreTheSameRobotWithLargeTurnsPerStep) {
  // 10 Hz inner steps at up to 1.6 rad/s turn by up to 0.16 rad: ArcPose's integrate_exact path.
  RobotProfile p;
  p.driver.inner_rate_hz = 10.0;
  p.disturbances.encoder_noise_counts_std = 2.0;
  expect_steps_are_plant_periods(p, 1.6);
}

}  // namespace
}  // namespace ts::core
