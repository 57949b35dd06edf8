#pragma once
// One control period of a wheel-level robot, shared by RobotPlant (plant.cpp) and ScenarioPlant
// (scenarios.cpp): the RobotBody stepped at the inner rate, odometry updated from its encoder
// readings after every inner step (the firmware's encoder task), and the measured rim speeds of the
// whole period from the encoder counts.
//
// Time is an argument (dt_s [s], inner_rate_hz [Hz]); setpoints are wheel angular speeds [rad/s]
// carried in WheelSpeeds' left/right fields. No state of its own; the caller's thread.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "trackstation/core/plant.hpp"

namespace ts::core::detail {

struct WheelPeriod {
  bool saturated = false;      ///< a wheel command hit its limit in any inner step
  WheelSpeeds measured_mps{};  ///< rim speeds from the encoder counts over the period [m/s]
};

/// dt_s split into round(dt_s * inner_rate_hz) inner steps (at least one); before each,
/// setpoints_radps(step_dt) gives the setpoints for it.
template <typename Setpoints>
WheelPeriod step_wheel_period(RobotBody& body, ArcOdometry& odometry, double inner_rate_hz, double dt_s,
                              Setpoints&& setpoints_radps) {
  const double inner_dt = 1.0 / inner_rate_hz;
  const int steps = std::max(1, static_cast<int>(std::lround(dt_s / inner_dt)));
  const double step_dt = dt_s / steps;
  const std::int64_t left_start = body.left_reading(), right_start = body.right_reading();
  WheelPeriod period;
  for (int i = 0; i < steps; ++i) {
    const WheelSpeeds set_radps = setpoints_radps(step_dt);
    const std::int64_t l0 = body.left_reading(), r0 = body.right_reading();
    body.step(set_radps.left_mps, set_radps.right_mps, step_dt);
    period.saturated = period.saturated || body.saturated();
    odometry.update(static_cast<double>(body.left_reading() - l0),
                    static_cast<double>(body.right_reading() - r0));
  }
  const double mpc = odometry.metres_per_count();
  period.measured_mps = {static_cast<double>(body.left_reading() - left_start) * mpc / dt_s,
                         static_cast<double>(body.right_reading() - right_start) * mpc / dt_s};
  return period;
}

}  // namespace ts::core::detail
