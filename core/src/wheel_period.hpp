#pragma once
// One control period of a wheel-level robot, shared by RobotPlant (plant.cpp) and ScenarioPlant
// (scenarios.cpp): the RobotBody stepped at the inner rate, odometry updated from its encoder
// readings after every inner step (the firmware's encoder task; RobotBody::run_with_odometry), and the
// measured rim speeds of the whole period from the encoder counts.
//
// Time is an argument (dt_s [s], inner_rate_hz [Hz]); setpoints are wheel angular speeds [rad/s]
// carried in WheelSpeeds' left/right fields. No state of its own; the caller's thread.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "plant_model.hpp"
#include "trackstation/core/plant.hpp"

namespace ts::core::detail {

struct WheelPeriod {
  bool saturated = false;      ///< a wheel command hit its limit in any inner step
  WheelSpeeds measured_mps{};  ///< rim speeds from the encoder counts over the period [m/s]
};

/// dt_s split into round(dt_s * inner_rate_hz) inner steps (at least one); before each,
/// setpoints_radps(time_s, step_dt) gives the setpoints for it (time_s: the body's time at its start).
template <typename Setpoints>
WheelPeriod step_wheel_period(RobotBody& body, ArcOdometry& odometry, double inner_rate_hz, double dt_s,
                              Setpoints&& setpoints_radps) {
  const double inner_dt = 1.0 / inner_rate_hz;
  const int steps = std::max(1, static_cast<int>(std::lround(dt_s / inner_dt)));
  const double step_dt = dt_s / steps;
  const std::int64_t left_start = body.left_reading(), right_start = body.right_reading();
  WheelPeriod period;
  body.run_with_odometry(
      steps, step_dt, odometry, [&](double time_s) { return setpoints_radps(time_s, step_dt); },
      [&](std::int64_t, std::int64_t, bool saturated) { period.saturated = period.saturated || saturated; });
  const double mpc = odometry.metres_per_count();
  period.measured_mps = {static_cast<double>(body.left_reading() - left_start) * mpc / dt_s,
                         static_cast<double>(body.right_reading() - right_start) * mpc / dt_s};
  return period;
}

}  // namespace ts::core::detail
