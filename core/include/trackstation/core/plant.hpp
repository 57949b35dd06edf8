#pragma once
// Simulated robots behind one interface: the ideal kinematic plant (Eq. 6) and the wheel-level
// robot plant that stands in for the real robot of Section VI.
//
// Thread: one thread at a time. advance() does not allocate. Time is an argument.

#include <cstdint>
#include <random>

#include "trackstation/core/kinematics.hpp"
#include "trackstation/core/odometry.hpp"
#include "trackstation/core/robot_profile.hpp"

namespace ts::core {

class Plant {
 public:
  virtual ~Plant() = default;
  /// Puts the robot at `pose`, at rest, with odometry equal to it.
  virtual void reset(const Pose& pose) = 0;
  /// Applies the commanded body velocity for dt_s.
  virtual void advance(const BodyVelocity& command, double dt_s) = 0;
  /// The pose the controller sees (odometry for the robot plant).
  virtual Pose measured_pose() const = 0;
  /// Ground truth.
  virtual Pose true_pose() const = 0;
  /// Wheel rim speeds as measured over the last advance() [m/s].
  virtual WheelSpeeds measured_wheel_speeds() const = 0;
  /// Whether a wheel-speed or voltage limit was hit during the last advance() (the acceleration
  /// ramp of the setpoint is normal operation and does not count).
  virtual bool saturated() const = 0;
};

enum class Integrator { kExact, kEuler };

/// Eq. 6 with the command held over each sample, integrated exactly (default) or by Euler.
class IdealPlant final : public Plant {
 public:
  IdealPlant(DriveGeometry geometry, Integrator integrator = Integrator::kExact)
      : geometry_(geometry), integrator_(integrator) {}
  void reset(const Pose& pose) override;
  void advance(const BodyVelocity& command, double dt_s) override {
    pose_ = integrator_ == Integrator::kExact ? integrate_exact(pose_, command, dt_s)
                                              : integrate_euler(pose_, command, dt_s);
    wheels_ = wheel_speeds_from_body(command, geometry_.wheel_base_m);
  }
  Pose measured_pose() const override { return pose_; }
  Pose true_pose() const override { return pose_; }
  WheelSpeeds measured_wheel_speeds() const override { return wheels_; }
  bool saturated() const override { return false; }

 private:
  DriveGeometry geometry_;
  Integrator integrator_;
  Pose pose_{};
  WheelSpeeds wheels_{};
};

/// One wheel's motor driver: setpoint limiting (speed and acceleration), PID with the paper's
/// gains on the filtered encoder speed, voltage saturation with anti-windup (integration
/// stops while the output is saturated in the direction of the error), first-order geared
/// DC motor. Exposed for the step-response test.
class WheelDrive {
 public:
  WheelDrive(const MotorDriverParams& driver, const RobotLimits& limits, double wheel_radius_m,
             double counts_per_wheel_rev);
  void reset();
  /// One inner period: setpoint [rad/s] at the wheel, dt_s = 1 / inner_rate_hz.
  void step(double setpoint_radps, double dt_s);
  double speed_radps() const { return speed_radps_; }  // true wheel speed
  double angle_rad() const { return angle_rad_; }      // true wheel angle (accumulated)
  double estimated_speed_radps() const { return filtered_speed_radps_; }
  double voltage_v() const { return voltage_v_; }
  double limited_setpoint_radps() const { return limited_setpoint_radps_; }
  /// Speed limit or voltage saturation in the last step.
  bool saturated() const { return saturated_; }
  /// The setpoint was rate-limited by the acceleration limit in the last step.
  bool accel_limited() const { return accel_limited_; }
  /// Encoder count (integer, from the true wheel angle).
  std::int64_t encoder_count() const;

 private:
  MotorDriverParams driver_;
  RobotLimits limits_;
  double wheel_radius_m_;
  double counts_per_wheel_rev_;
  double speed_radps_{0}, angle_rad_{0}, integral_{0}, filtered_speed_radps_{0}, prev_error_{0};
  double voltage_v_{0}, limited_setpoint_radps_{0};
  std::int64_t last_count_{0};
  bool saturated_{false};
  bool accel_limited_{false};
};

/// The robot's physical part without its odometry: two WheelDrives, slip between rim and ground,
/// ground truth, and the (noisy) encoder readings, one inner period per step(). RobotPlant runs it
/// at the inner rate; the firmware's host backend runs it 1 ms at a time as its motors and encoders,
/// so both simulate the same robot bit for bit.
class RobotBody {
 public:
  RobotBody(const RobotProfile& profile, std::uint64_t seed);
  /// At rest at `pose`, encoders at 0, noise reseeded, time 0.
  void reset(const Pose& pose);
  /// One inner period with the wheel setpoints [rad/s] held: drives, slip, truth, then one encoder
  /// reading per wheel (left first; each draws its read noise), then time += dt_s.
  void step(double left_setpoint_radps, double right_setpoint_radps, double dt_s);
  /// Encoder readings taken at the end of the last step() [counts]: true count + read noise.
  std::int64_t left_reading() const { return left_reading_; }
  std::int64_t right_reading() const { return right_reading_; }
  const Pose& true_pose() const { return truth_; }
  /// A speed limit or voltage saturation in the last step().
  bool saturated() const { return saturated_; }
  /// Simulated time since reset [s] (slip windows refer to it).
  double time_s() const { return time_s_; }
  const WheelDrive& left() const { return left_; }
  const WheelDrive& right() const { return right_; }
  const RobotProfile& profile() const { return profile_; }

 private:
  std::int64_t encoder_reading(const WheelDrive& wheel);
  RobotProfile profile_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  WheelDrive left_, right_;
  Pose truth_{};
  std::int64_t left_reading_{0}, right_reading_{0};
  double time_s_{0};
  bool saturated_{false};
};

/// The wheel-level robot: a RobotBody at the inner rate and odometry from its encoder readings.
class RobotPlant final : public Plant {
 public:
  RobotPlant(const RobotProfile& profile, std::uint64_t seed);
  void reset(const Pose& pose) override;
  void advance(const BodyVelocity& command, double dt_s) override;
  Pose measured_pose() const override { return odometry_.pose(); }
  Pose true_pose() const override { return body_.true_pose(); }
  WheelSpeeds measured_wheel_speeds() const override { return measured_wheels_; }
  bool saturated() const override { return saturated_; }
  /// Simulated time since reset [s] (slip windows refer to it).
  double time_s() const { return body_.time_s(); }
  const RobotProfile& profile() const { return body_.profile(); }

 private:
  RobotBody body_;
  Odometry odometry_;
  WheelSpeeds measured_wheels_{};
  bool saturated_{false};
};

}  // namespace ts::core
