#pragma once
// HAL: the board's millisecond clock.
//
// Context: read by the main loop (the robot's and the bridge's tick) only. Never from an interrupt.
// Backends: host (the simulator's own clock, moved by HostSystem::advance_ms); mps2 (TickClock, the
// board's tick interrupt); k64f (PitClock, PIT channel 0).

#include <cstdint>

namespace ts::firmware::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  /// [ms] since power-on; wraps after 49.7 days (compare with unsigned differences).
  virtual std::uint32_t now_ms() const = 0;
};

}  // namespace ts::firmware::hal
