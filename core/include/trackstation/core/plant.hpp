#pragma once
// Simulated robots behind one interface: the ideal kinematic plant (Eq. 6) and the wheel-level
// robot plant that stands in for the real robot of Section VI.
//
// Thread: one thread at a time. advance() does not allocate. Time is an argument.

#include <array>
#include <cstdint>
#include <limits>
#include <random>

#include "trackstation/core/arc_pose.hpp"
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
  double speed_radps() const { return state_.speed_radps; }  // true wheel speed
  double angle_rad() const { return state_.angle_rad; }      // true wheel angle (accumulated)
  double estimated_speed_radps() const { return state_.filtered_speed_radps; }
  double voltage_v() const { return state_.voltage_v; }
  double limited_setpoint_radps() const { return state_.limited_setpoint_radps; }
  /// Speed limit or voltage saturation in the last step.
  bool saturated() const { return state_.saturated; }
  /// The setpoint was rate-limited by the acceleration limit in the last step.
  bool accel_limited() const { return state_.accel_limited; }
  /// Encoder count (integer, from the true wheel angle).
  std::int64_t encoder_count() const { return state_.count; }

 private:
  friend class RobotBody;  // runs advance() on copies of the state in its inner loop
  /// Count differences per step whose raw speed is kept (|difference| <= this).
  static constexpr int kRawSpeedTableHalf = 128;
  /// What a step needs of dt_s that does not change while dt_s does not: limits and decays.
  struct StepConstants {
    double dt_s{std::numeric_limits<double>::quiet_NaN()};  // NaN: not yet computed
    double max_speed_radps{0}, max_delta_radps{0}, filter_alpha{0}, motor_decay{0};
  };
  /// The raw speed of one count difference, kept with the step length it was computed for (the
  /// runner's control periods differ in their last bits, so the step length changes often and only
  /// the few differences a period meets are recomputed).
  struct RawSpeed {
    double dt_s{std::numeric_limits<double>::quiet_NaN()};  // NaN: not yet computed
    double radps{0};
  };
  /// What a step changes.
  struct State {
    double speed_radps{0}, angle_rad{0}, integral{0}, filtered_speed_radps{0}, prev_error{0};
    double voltage_v{0}, limited_setpoint_radps{0};
    std::int64_t last_count{0};
    std::int64_t count{0};  // count_of_angle(angle_rad)
    bool saturated{false};
    bool accel_limited{false};
  };
  void prepare(double dt_s) {
    if (dt_s != constants_.dt_s) set_step_constants(dt_s);
  }
  void set_step_constants(double dt_s);
  /// One inner period on `s`, after prepare(dt_s): the model (plant_model.hpp). kDerivative: the
  /// driver has a derivative gain (without one its term is 0 and is not computed).
  template <bool kDerivative>
  void advance(State& s, double setpoint_radps, double dt_s);
  double raw_speed_radps(std::int64_t count_difference, double dt_s);
  std::int64_t count_of_angle(double angle_rad) const;

  MotorDriverParams driver_;
  RobotLimits limits_;
  double wheel_radius_m_;
  double counts_per_wheel_rev_;
  double counts_per_rad_;  // counts_per_wheel_rev_ / (2 pi), for count_of_angle's first estimate
  StepConstants constants_;
  std::array<RawSpeed, 2 * kRawSpeedTableHalf + 1> raw_speeds_{};
  State state_;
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
  const Pose& true_pose() const { return truth_.pose(); }
  /// A speed limit or voltage saturation in the last step().
  bool saturated() const { return saturated_; }
  /// Simulated time since reset [s] (slip windows refer to it).
  double time_s() const { return time_s_; }
  const WheelDrive& left() const { return left_; }
  const WheelDrive& right() const { return right_; }
  const RobotProfile& profile() const { return profile_; }

  /// `steps` step()s of dt_s each, bit for bit, with the state in locals: before each,
  /// setpoints_radps(time_s) gives the wheel setpoints (left_mps/right_mps fields, rad/s) for it; after
  /// each, on_step(left_reading, right_reading, saturated). Defined in plant_model.hpp (core's plants).
  template <typename Setpoints, typename OnStep>
  void run(int steps, double dt_s, Setpoints&& setpoints_radps, OnStep&& on_step);
  /// run(), and after each step odometry.update() with the readings' increments, bit for bit; the
  /// truth's and the odometry's arcs go side by side (ArcPosePair). Defined in plant_model.hpp.
  template <typename Setpoints, typename OnStep>
  void run_with_odometry(int steps, double dt_s, ArcOdometry& odometry, Setpoints&& setpoints_radps,
                         OnStep&& on_step);

 private:
  /// Steps of one run_wheels call: run() takes the truth's arcs after each such chunk,
  /// run_with_odometry takes both arcs a few steps behind the wheels within it.
  static constexpr int kChunkSteps = 128;
  /// What the wheels' steps leave for the arcs: each rim's travel over the ground [m] and the encoder
  /// readings [counts], per step.
  struct Chunk {
    std::array<double, kChunkSteps> left_m, right_m;
    std::array<std::int64_t, kChunkSteps> left_reading, right_reading;
  };
  /// steps (at most kChunkSteps) of run()'s wheels, slip and readings into chunk, not the truth; after
  /// step i, after_step(i, left_reading, right_reading, saturated).
  template <typename Setpoints, typename AfterStep>
  void run_wheels(int steps, double dt_s, Setpoints& setpoints_radps, AfterStep& after_step, Chunk& chunk);
  /// run_wheels for a driver with a derivative gain (kDerivative) or without, and for steps that may
  /// meet slip or read noise (kDisturbed) or meet neither.
  template <bool kDerivative, bool kDisturbed, typename Setpoints, typename AfterStep>
  void run_wheels(int steps, double dt_s, Setpoints& setpoints_radps, AfterStep& after_step, Chunk& chunk);
  std::int64_t encoder_reading(std::int64_t count);
  RobotProfile profile_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  WheelDrive left_, right_;
  ArcPose truth_;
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
  ArcOdometry odometry_;
  WheelSpeeds measured_wheels_{};
  bool saturated_{false};
};

}  // namespace ts::core
