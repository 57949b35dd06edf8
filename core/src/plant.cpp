#include "trackstation/core/plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>

#include "plant_model.hpp"
#include "wheel_period.hpp"

namespace ts::core {

// ---------------------------------------------------------------------------------------------
void IdealPlant::reset(const Pose& pose) {
  pose_ = pose;
  wheels_ = {};
}

// ---------------------------------------------------------------------------------------------
WheelDrive::WheelDrive(const MotorDriverParams& driver, const RobotLimits& limits, double wheel_radius_m,
                       double counts_per_wheel_rev)
    : driver_(driver),
      limits_(limits),
      wheel_radius_m_(wheel_radius_m),
      counts_per_wheel_rev_(counts_per_wheel_rev),
      counts_per_rad_(counts_per_wheel_rev / (2.0 * std::numbers::pi)) {}

void WheelDrive::reset() {
  state_ = State{};
  state_.count = count_of_angle(state_.angle_rad);
}

void WheelDrive::set_step_constants(double dt_s) {
  StepConstants& c = constants_;
  c.dt_s = dt_s;
  c.max_speed_radps = limits_.max_wheel_speed_mps / wheel_radius_m_;
  c.max_delta_radps = limits_.max_wheel_accel_mps2 / wheel_radius_m_ * dt_s;
  const double tau_f = driver_.speed_filter_time_constant_s;
  c.filter_alpha = tau_f > 0.0 ? 1.0 - std::exp(-dt_s / tau_f) : 1.0;
  c.motor_decay = std::exp(-dt_s / driver_.motor_time_constant_s);
}

void WheelDrive::step(double setpoint_radps, double dt_s) {
  prepare(dt_s);
  if (driver_.kd_v_s_per_rad != 0.0)
    advance<true>(state_, setpoint_radps, dt_s);
  else
    advance<false>(state_, setpoint_radps, dt_s);
}

// ---------------------------------------------------------------------------------------------
RobotBody::RobotBody(const RobotProfile& profile, std::uint64_t seed)
    : profile_(profile),
      seed_(seed),
      rng_(seed),
      left_(profile.driver, profile.limits, profile.geometry.wheel_radius_m, profile.counts_per_wheel_rev()),
      right_(profile.driver, profile.limits, profile.geometry.wheel_radius_m,
             profile.counts_per_wheel_rev()) {}

void RobotBody::reset(const Pose& pose) {
  rng_.seed(seed_);
  noise_.reset();
  left_.reset();
  right_.reset();
  truth_.reset(pose);
  left_reading_ = right_reading_ = 0;
  time_s_ = 0.0;
  saturated_ = false;
}

void RobotBody::step(double left_setpoint_radps, double right_setpoint_radps, double dt_s) {
  run(
      1, dt_s,
      [&](double) {
        return WheelSpeeds{left_setpoint_radps, right_setpoint_radps};
      },
      [](std::int64_t, std::int64_t, bool) {});
}

// ---------------------------------------------------------------------------------------------
RobotPlant::RobotPlant(const RobotProfile& profile, std::uint64_t seed)
    : body_(profile, seed), odometry_(profile.geometry, profile.counts_per_wheel_rev()) {}

void RobotPlant::reset(const Pose& pose) {
  body_.reset(pose);
  odometry_.reset(pose);
  measured_wheels_ = {};
  saturated_ = false;
}

void RobotPlant::advance(const BodyVelocity& command, double dt_s) {
  const RobotProfile& profile = body_.profile();
  const DriveGeometry& g = profile.geometry;
  const WheelSpeeds set_mps = wheel_speeds_from_body(command, g.wheel_base_m);  // Eqs. 1-2
  // The same setpoints for every inner step; odometry from the encoders at the inner rate.
  const WheelSpeeds set_radps{set_mps.left_mps / g.wheel_radius_m, set_mps.right_mps / g.wheel_radius_m};
  const detail::WheelPeriod period = detail::step_wheel_period(
      body_, odometry_, profile.driver.inner_rate_hz, dt_s, [&](double, double) { return set_radps; });
  saturated_ = period.saturated;
  measured_wheels_ = period.measured_mps;
}

}  // namespace ts::core
