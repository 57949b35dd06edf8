#pragma once
// HAL: the motor driver's speed command (paper Section II: each wheel's driver runs its own PID
// speed loop with speed and acceleration limits; the robot only sends setpoints).
//
// Context: the main loop only (the robot's 1 ms tick). Non-blocking.

namespace ts::firmware::hal {

class MotorDriver {
 public:
  virtual ~MotorDriver() = default;
  /// Wheel angular speed setpoints [rad/s] at the wheel (positive drives forward). Held until the
  /// next call. The driver applies its own speed and acceleration limits.
  virtual void set_wheel_speeds(float left_radps, float right_radps) = 0;
  /// True while the driver reports a fault (over-current, supply, communication).
  virtual bool fault() const = 0;
};

}  // namespace ts::firmware::hal
