#pragma once
// The wheel-level robot's model, inline for the plants' inner loop: WheelDrive::advance (one wheel's
// inner period) and RobotBody::run_wheels (inner periods of both wheels, slip and encoder readings,
// the state in locals so that it stays in registers), with the arcs of their travel: the truth's alone
// after each chunk of steps (RobotBody::run), or the truth's and the odometry's side by side a few
// steps behind the wheels in the same loop (RobotBody::run_with_odometry, ArcPosePair).
// WheelDrive::step and RobotBody::step (plant.cpp) are the same code with one step.
//
// Time is an argument (dt_s [s]); the caller's thread.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#if defined(__SSE2__) && defined(__x86_64__)
#include <emmintrin.h>
#endif

#include "trackstation/core/plant.hpp"

namespace ts::core {

namespace detail {
/// The integer nearest to x in the current rounding mode (ties to even), for |x| < 2^62: the one
/// conversion instruction where SSE2 has it.
inline std::int64_t nearest_integer(double x) {
#if defined(__SSE2__) && defined(__x86_64__)
  return _mm_cvtsd_si64(_mm_set_sd(x));
#else
  return static_cast<std::int64_t>(std::nearbyint(x));
#endif
}
}  // namespace detail

inline std::int64_t WheelDrive::count_of_angle(double angle_rad) const {
  // The count is floor(angle / (2 pi) * counts per rev), rounded as written. angle * counts_per_rad_ is
  // within a few ulp of that product, so both have the same floor unless the product lies within
  // kMargin of an integer; there, and for very large or non-finite angles, the expression as written.
  // The floor of an estimate that is not near an integer is the nearest integer to estimate - 1/2.
  constexpr double kFastLimit = 4294967296.0;  // 2^32 counts: a few ulp stay below 1e-6 counts
  constexpr double kMargin = 1e-5;
  const double estimate = angle_rad * counts_per_rad_;
  if (std::abs(estimate) < kFastLimit) {
    const double shifted = estimate - 0.5;
    const std::int64_t nearest = detail::nearest_integer(shifted);
    if (std::abs(shifted - static_cast<double>(nearest)) < 0.5 - kMargin) return nearest;
  }
  return static_cast<std::int64_t>(std::floor(angle_rad / (2.0 * std::numbers::pi) * counts_per_wheel_rev_));
}

inline double WheelDrive::raw_speed_radps(std::int64_t count_difference, double dt_s) {
  if (count_difference >= -kRawSpeedTableHalf && count_difference <= kRawSpeedTableHalf) {
    RawSpeed& kept = raw_speeds_[static_cast<std::size_t>(count_difference + kRawSpeedTableHalf)];
    if (kept.dt_s != dt_s) {
      kept.radps =
          static_cast<double>(count_difference) * 2.0 * std::numbers::pi / counts_per_wheel_rev_ / dt_s;
      kept.dt_s = dt_s;
    }
    return kept.radps;
  }
  return static_cast<double>(count_difference) * 2.0 * std::numbers::pi / counts_per_wheel_rev_ / dt_s;
}

template <bool kDerivative>
inline void WheelDrive::advance(State& s, double setpoint_radps, double dt_s) {
  const StepConstants& c = constants_;
  // Setpoint limits: wheel speed, then wheel acceleration (a ramp).
  const double max_speed = c.max_speed_radps;
  const double max_delta = c.max_delta_radps;
  double target = std::clamp(setpoint_radps, -max_speed, max_speed);
  s.saturated = target != setpoint_radps;
  const double delta = target - s.limited_setpoint_radps;
  s.accel_limited = std::abs(delta) > max_delta;  // a ramp, not a saturation
  if (s.accel_limited) target = s.limited_setpoint_radps + std::copysign(max_delta, delta);
  s.limited_setpoint_radps = target;

  // Speed estimate from the encoder: count difference over the period, first-order low-pass.
  const double raw = raw_speed_radps(s.count - s.last_count, dt_s);
  s.last_count = s.count;
  s.filtered_speed_radps += c.filter_alpha * (raw - s.filtered_speed_radps);

  // PID with clamping anti-windup; the derivative term only with a derivative gain (kDerivative: kd 0
  // adds 0).
  const double error = s.limited_setpoint_radps - s.filtered_speed_radps;
  const double d_term = kDerivative ? driver_.kd_v_s_per_rad * ((error - s.prev_error) / dt_s) : 0.0;
  s.prev_error = error;
  const double integral_next = s.integral + driver_.ki_v_per_rad * error * dt_s;
  double u = driver_.kp_v_per_radps * error + integral_next;
  if constexpr (kDerivative) u += d_term;
  if (std::abs(u) > driver_.supply_v) {
    s.saturated = true;
    if ((u > 0) != (error > 0)) s.integral = integral_next;  // integrating pulls out of saturation
    u = std::clamp(driver_.kp_v_per_radps * error + s.integral + d_term, -driver_.supply_v, driver_.supply_v);
  } else {
    s.integral = integral_next;
  }
  s.voltage_v = u;

  // Motor: tau dw/dt = -w + K u, integrated exactly over dt with u held.
  const double tau = driver_.motor_time_constant_s;
  const double w_inf = driver_.motor_gain_radps_per_v * u;
  const double decay = c.motor_decay;
  s.angle_rad += w_inf * dt_s + (s.speed_radps - w_inf) * tau * (1.0 - decay);
  s.speed_radps = w_inf + (s.speed_radps - w_inf) * decay;
  s.count = count_of_angle(s.angle_rad);
}

template <typename Setpoints, typename AfterStep>
void RobotBody::run_wheels(int steps, double dt_s, Setpoints& setpoints_radps, AfterStep& after_step,
                           Chunk& chunk) {
  // The loop is compiled for what these steps meet: a derivative gain or none, and slip or read noise
  // or neither. Steps that end before the slip window (with a step to spare for time's rounding) or
  // start after it slip nowhere.
  const DisturbanceParams& d = profile_.disturbances;
  const bool slip = (d.wheel_slip_fraction != 0.0 || d.wheel_slip_left_extra != 0.0) &&
                    time_s_ + (steps + 1) * dt_s >= d.slip_start_s && time_s_ < d.slip_end_s;
  const bool disturbed = slip || !(d.encoder_noise_counts_std <= 0.0);
  if (profile_.driver.kd_v_s_per_rad != 0.0) {
    if (disturbed)
      run_wheels<true, true>(steps, dt_s, setpoints_radps, after_step, chunk);
    else
      run_wheels<true, false>(steps, dt_s, setpoints_radps, after_step, chunk);
  } else {
    if (disturbed)
      run_wheels<false, true>(steps, dt_s, setpoints_radps, after_step, chunk);
    else
      run_wheels<false, false>(steps, dt_s, setpoints_radps, after_step, chunk);
  }
}

template <bool kDerivative, bool kDisturbed, typename Setpoints, typename AfterStep>
void RobotBody::run_wheels(int steps, double dt_s, Setpoints& setpoints_radps, AfterStep& after_step,
                           Chunk& chunk) {
  const DriveGeometry& g = profile_.geometry;
  const DisturbanceParams& d = profile_.disturbances;
  left_.prepare(dt_s);
  right_.prepare(dt_s);
  WheelDrive::State left = left_.state_, right = right_.state_;
  const double wheel_radius_m = g.wheel_radius_m;
  double time_s = time_s_;
  std::int64_t left_reading = left_reading_, right_reading = right_reading_;
  bool saturated = saturated_;
  for (int i = 0; i < steps; ++i) {
    const WheelSpeeds set = setpoints_radps(time_s);
    const double left_angle0 = left.angle_rad, right_angle0 = right.angle_rad;
    left_.advance<kDerivative>(left, set.left_mps, dt_s);
    right_.advance<kDerivative>(right, set.right_mps, dt_s);
    saturated = left.saturated || right.saturated;
    // Ground truth: rim travel less slip (its arc is the caller's). Without slip the factor is 1.
    const auto k = static_cast<std::size_t>(i);
    chunk.left_m[k] = (left.angle_rad - left_angle0) * wheel_radius_m;
    chunk.right_m[k] = (right.angle_rad - right_angle0) * wheel_radius_m;
    if constexpr (kDisturbed) {
      const bool slipping = time_s >= d.slip_start_s && time_s < d.slip_end_s;
      const double slip = slipping ? d.wheel_slip_fraction : 0.0;
      const double slip_left =
          slipping ? std::min(1.0, d.wheel_slip_fraction + d.wheel_slip_left_extra) : 0.0;
      chunk.left_m[k] *= 1.0 - slip_left;
      chunk.right_m[k] *= 1.0 - slip;
      // The encoders, read at the inner rate (the encoder task of the firmware).
      left_reading = encoder_reading(left.count);
      right_reading = encoder_reading(right.count);
    } else {
      left_reading = left.count;
      right_reading = right.count;
    }
    chunk.left_reading[k] = left_reading;
    chunk.right_reading[k] = right_reading;
    time_s += dt_s;
    after_step(i, left_reading, right_reading, saturated);
  }
  left_.state_ = left;
  right_.state_ = right;
  time_s_ = time_s;
  left_reading_ = left_reading;
  right_reading_ = right_reading;
  saturated_ = saturated;
}

template <typename Setpoints, typename OnStep>
void RobotBody::run(int steps, double dt_s, Setpoints&& setpoints_radps, OnStep&& on_step) {
  const double base_m = profile_.geometry.wheel_base_m;
  Chunk chunk;
  auto after_step = [&](int, std::int64_t left_reading, std::int64_t right_reading, bool saturated) {
    on_step(left_reading, right_reading, saturated);
  };
  for (int done = 0; done < steps;) {
    const int n = std::min(kChunkSteps, steps - done);
    run_wheels(n, dt_s, setpoints_radps, after_step, chunk);
    ArcPose truth = truth_;
    for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k)
      truth.advance((chunk.left_m[k] + chunk.right_m[k]) / 2.0,
                    (chunk.right_m[k] - chunk.left_m[k]) / base_m);
    truth_ = truth;
    done += n;
  }
}

template <typename Setpoints, typename OnStep>
void RobotBody::run_with_odometry(int steps, double dt_s, ArcOdometry& odometry, Setpoints&& setpoints_radps,
                                  OnStep&& on_step) {
  // The arcs trail the wheels by kArcLag steps in the same loop: the wheels' steps are one long chain
  // of dependent operations, the arcs fill the cycles it leaves idle.
  constexpr int kArcLag = 4;
  using Pair = ArcPosePair::Pair;
  const double metres_per_count = odometry.metres_per_count();
  Chunk chunk;
  for (int done = 0; done < steps;) {
    const int n = std::min(kChunkSteps, steps - done);
    ArcPosePair arcs(truth_, odometry.arc_pose(), profile_.geometry.wheel_base_m, odometry.wheel_base_m());
    std::int64_t left0 = left_reading_, right0 = right_reading_;
    int arcs_done = 0;
    auto arc = [&] {  // step arcs_done's arcs; the odometry's from ArcOdometry::update's distances
      const auto k = static_cast<std::size_t>(arcs_done++);
      const double odometry_left_m = static_cast<double>(chunk.left_reading[k] - left0) * metres_per_count;
      const double odometry_right_m = static_cast<double>(chunk.right_reading[k] - right0) * metres_per_count;
      left0 = chunk.left_reading[k];
      right0 = chunk.right_reading[k];
      arcs.advance(Pair{chunk.left_m[k], odometry_left_m}, Pair{chunk.right_m[k], odometry_right_m});
    };
    auto after_step = [&](int i, std::int64_t left_reading, std::int64_t right_reading, bool saturated) {
      on_step(left_reading, right_reading, saturated);
      if (i >= kArcLag) arc();
    };
    run_wheels(n, dt_s, setpoints_radps, after_step, chunk);
    while (arcs_done < n) arc();
    arcs.store();
    done += n;
  }
}

inline std::int64_t RobotBody::encoder_reading(std::int64_t count) {
  const double std_counts = profile_.disturbances.encoder_noise_counts_std;
  if (std_counts <= 0.0) return count;
  return count + static_cast<std::int64_t>(std::llround(std_counts * noise_(rng_)));
}

}  // namespace ts::core
