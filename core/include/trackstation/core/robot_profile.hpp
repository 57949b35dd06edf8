#pragma once
// Everything that describes one robot: geometry, limits, the motor driver's speed loop,
// encoders, and the simulated disturbances. Defaults are the paper's robot (Section II)
// where the paper gives a number, and documented choices (docs/robot-profile.md) where not.

#include <cstdint>
#include <string>

#include "trackstation/core/kinematics.hpp"

namespace ts::core {

struct RobotLimits {
  double max_wheel_speed_mps{0.6};   // rim speed limit of each wheel
  double max_wheel_accel_mps2{1.0};  // rim acceleration limit of each wheel
};

/// Per-wheel speed loop in the motor driver (paper Section II): a PID on wheel angular speed
/// [rad/s] whose output is the motor voltage [V], P 5, I 10, D 0, run at inner_rate_hz.
struct MotorDriverParams {
  double kp_v_per_radps{5.0};
  double ki_v_per_rad{10.0};
  double kd_v_s_per_rad{0.0};
  double inner_rate_hz{1000.0};
  double supply_v{24.0};  // voltage saturation (the paper's 24 V battery bank)
  /// Geared DC motor, first order at the wheel: tau dw/dt = -w + gain * u. Closed loop with the PI:
  ///   T(s) = gain (Kp s + Ki) / (tau s^2 + (1 + gain Kp) s + gain Ki).
  /// With tau = Kp / Ki = 0.5 s the motor pole cancels the PI zero at s = -Ki / Kp, leaving
  /// T(s) = 1 / (s / p + 1), p = gain Kp / tau = 22 rad/s: overdamped, rise time 2.197 / p = 0.1 s.
  double motor_gain_radps_per_v{2.2};
  double motor_time_constant_s{0.5};
  double gear_ratio{30.0};  // motor turns per wheel turn (encoder is on the motor shaft)
  /// The driver's speed estimate: encoder count difference per inner period, low-pass filtered.
  double speed_filter_time_constant_s{0.004};
};

struct EncoderParams {
  int counts_per_motor_rev{2000};  // quadrature counts per motor-shaft revolution (500 lines x 4)
};

/// Simulated disturbances; all zero by default. Seeded and reproducible.
struct DisturbanceParams {
  double encoder_noise_counts_std{0.0};  // read noise on each encoder reading [counts], not accumulated
  double wheel_slip_fraction{0.0};       // fraction of rim speed lost at the ground, both wheels
  double wheel_slip_left_extra{0.0};     // additional slip on the left wheel only
  double slip_start_s{0.0};              // slip acts in [slip_start_s, slip_end_s)
  double slip_end_s{1e300};
};

struct RobotProfile {
  std::string name{"paper-robot"};
  DriveGeometry geometry;
  RobotLimits limits;
  MotorDriverParams driver;
  EncoderParams encoder;
  DisturbanceParams disturbances;

  double counts_per_wheel_rev() const { return encoder.counts_per_motor_rev * driver.gear_ratio; }
};

}  // namespace ts::core
