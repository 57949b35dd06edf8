#include "trackstation/core/plant.hpp"

#include <algorithm>
#include <cmath>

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
      counts_per_wheel_rev_(counts_per_wheel_rev) {}

void WheelDrive::reset() {
  speed_radps_ = angle_rad_ = integral_ = filtered_speed_radps_ = prev_error_ = 0.0;
  voltage_v_ = limited_setpoint_radps_ = 0.0;
  last_count_ = 0;
  saturated_ = accel_limited_ = false;
}

std::int64_t WheelDrive::encoder_count() const {
  return static_cast<std::int64_t>(std::floor(angle_rad_ / (2.0 * std::numbers::pi) * counts_per_wheel_rev_));
}

void WheelDrive::step(double setpoint_radps, double dt_s) {
  saturated_ = false;
  // Setpoint limits: wheel speed, then wheel acceleration (a ramp).
  const double max_speed = limits_.max_wheel_speed_mps / wheel_radius_m_;
  const double max_delta = limits_.max_wheel_accel_mps2 / wheel_radius_m_ * dt_s;
  double target = std::clamp(setpoint_radps, -max_speed, max_speed);
  if (target != setpoint_radps) saturated_ = true;
  const double delta = target - limited_setpoint_radps_;
  accel_limited_ = std::abs(delta) > max_delta;  // a ramp, not a saturation
  if (accel_limited_) target = limited_setpoint_radps_ + std::copysign(max_delta, delta);
  limited_setpoint_radps_ = target;

  // Speed estimate from the encoder: count difference over the period, first-order low-pass.
  const std::int64_t count = encoder_count();
  const double raw =
      static_cast<double>(count - last_count_) * 2.0 * std::numbers::pi / counts_per_wheel_rev_ / dt_s;
  last_count_ = count;
  const double tau_f = driver_.speed_filter_time_constant_s;
  const double alpha = tau_f > 0.0 ? 1.0 - std::exp(-dt_s / tau_f) : 1.0;
  filtered_speed_radps_ += alpha * (raw - filtered_speed_radps_);

  // PID with clamping anti-windup.
  const double error = limited_setpoint_radps_ - filtered_speed_radps_;
  const double derivative = (error - prev_error_) / dt_s;
  prev_error_ = error;
  const double integral_next = integral_ + driver_.ki_v_per_rad * error * dt_s;
  double u = driver_.kp_v_per_radps * error + integral_next + driver_.kd_v_s_per_rad * derivative;
  if (std::abs(u) > driver_.supply_v) {
    saturated_ = true;
    if ((u > 0) != (error > 0)) integral_ = integral_next;  // integrating pulls out of saturation
    u = std::clamp(driver_.kp_v_per_radps * error + integral_ + driver_.kd_v_s_per_rad * derivative,
                   -driver_.supply_v, driver_.supply_v);
  } else {
    integral_ = integral_next;
  }
  voltage_v_ = u;

  // Motor: tau dw/dt = -w + K u, integrated exactly over dt with u held.
  const double tau = driver_.motor_time_constant_s;
  const double w_inf = driver_.motor_gain_radps_per_v * u;
  const double decay = std::exp(-dt_s / tau);
  angle_rad_ += w_inf * dt_s + (speed_radps_ - w_inf) * tau * (1.0 - decay);
  speed_radps_ = w_inf + (speed_radps_ - w_inf) * decay;
}

// ---------------------------------------------------------------------------------------------
RobotBody::RobotBody(const RobotProfile& profile, std::uint64_t seed)
    : profile_(profile),
      seed_(seed),
      rng_(seed),
      left_(profile.driver, profile.limits, profile.geometry.wheel_radius_m, profile.counts_per_wheel_rev()),
      right_(profile.driver, profile.limits, profile.geometry.wheel_radius_m,
             profile.counts_per_wheel_rev()) {}

std::int64_t RobotBody::encoder_reading(const WheelDrive& wheel) {
  const double std_counts = profile_.disturbances.encoder_noise_counts_std;
  const std::int64_t count = wheel.encoder_count();
  if (std_counts <= 0.0) return count;
  return count + static_cast<std::int64_t>(std::llround(std_counts * noise_(rng_)));
}

void RobotBody::reset(const Pose& pose) {
  rng_.seed(seed_);
  noise_.reset();
  left_.reset();
  right_.reset();
  truth_ = pose;
  left_reading_ = right_reading_ = 0;
  time_s_ = 0.0;
  saturated_ = false;
}

void RobotBody::step(double left_setpoint_radps, double right_setpoint_radps, double dt_s) {
  const DriveGeometry& g = profile_.geometry;
  const DisturbanceParams& d = profile_.disturbances;
  const double left_angle0 = left_.angle_rad(), right_angle0 = right_.angle_rad();
  left_.step(left_setpoint_radps, dt_s);
  right_.step(right_setpoint_radps, dt_s);
  saturated_ = left_.saturated() || right_.saturated();
  // Ground truth: rim travel less slip, as an arc.
  const bool slipping = time_s_ >= d.slip_start_s && time_s_ < d.slip_end_s;
  const double slip = slipping ? d.wheel_slip_fraction : 0.0;
  const double slip_left = slipping ? std::min(1.0, d.wheel_slip_fraction + d.wheel_slip_left_extra) : 0.0;
  const double dl = (left_.angle_rad() - left_angle0) * g.wheel_radius_m * (1.0 - slip_left);
  const double dr = (right_.angle_rad() - right_angle0) * g.wheel_radius_m * (1.0 - slip);
  truth_ = integrate_exact(truth_, BodyVelocity{(dl + dr) / 2.0, (dr - dl) / g.wheel_base_m}, 1.0);
  // The encoders, read at the inner rate (the encoder task of the firmware).
  left_reading_ = encoder_reading(left_);
  right_reading_ = encoder_reading(right_);
  time_s_ += dt_s;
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
  const detail::WheelPeriod period =
      detail::step_wheel_period(body_, odometry_, profile.driver.inner_rate_hz, dt_s, [&](double) {
        return WheelSpeeds{set_mps.left_mps / g.wheel_radius_m, set_mps.right_mps / g.wheel_radius_m};
      });
  saturated_ = period.saturated;
  measured_wheels_ = period.measured_mps;
}

}  // namespace ts::core
