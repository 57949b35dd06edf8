#pragma once
// The whole robot side on the host: the bridge application and the robot application (the real
// firmware code, on the HAL's host backend), a simulated radio between them, and core's wheel-level
// robot plant as motors and encoders. It runs on its own simulated clock: advance_ms() moves it, so
// the same system runs in real time (trackstation-robot-sim), N times faster, or as fast as
// possible (tests, the station's in-process transport).
//
// Thread: one thread at a time; nothing here blocks or reads a clock.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "trackstation/core/kinematics.hpp"
#include "trackstation/core/robot_profile.hpp"

namespace ts::firmware::host {

/// Named fault knobs of the simulated radio (both directions).
struct RadioFaults {
  double frame_loss = 0.0;            ///< probability that a radio payload is lost
  double byte_corruption = 0.0;       ///< probability per byte of a flipped bit
  std::uint32_t latency_ms = 10;      ///< one-way latency
  std::uint32_t drop_every_nth = 0;   ///< deterministic: drop every Nth payload (0: off)
};

struct HostSystemConfig {
  core::RobotProfile profile;            ///< the plant (wheels, encoders, noise, slip)
  std::uint64_t seed = 1;                ///< plant noise and radio faults
  RadioFaults radio;
  std::uint32_t failsafe_timeout_ms = 500;
  core::Pose initial_pose;               ///< where the simulated robot really stands at start
  std::uint8_t robot_id = 0;             ///< robot N: address 0x10 + N
  std::uint32_t serial_baud = 115200;    ///< the bridge's UART rate, modelled in simulated time
};

class HostSystem {
 public:
  explicit HostSystem(const HostSystemConfig& config);
  ~HostSystem();
  HostSystem(const HostSystem&) = delete;
  HostSystem& operator=(const HostSystem&) = delete;

  /// Bytes from the station into the bridge's UART (queued; consumed as simulated time passes).
  void serial_write(std::span<const std::uint8_t> bytes);
  /// Bytes the bridge's UART has sent towards the station since the last call; returns the count.
  std::size_t serial_read(std::span<std::uint8_t> out);

  /// Advances simulated time by dt_ms in 1 ms steps (robot control, radio, UART, plant).
  void advance_ms(std::uint32_t dt_ms);
  std::uint32_t now_ms() const;

  /// Ground truth and robot-side observations, for tests and the simulator's display.
  core::Pose true_pose() const;
  core::WheelSpeeds wheel_speeds() const;  ///< true rim speeds [m/s]

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ts::firmware::host
