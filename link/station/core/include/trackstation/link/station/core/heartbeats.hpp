#pragma once
// The station's heartbeats to the robot: due every 1 / heartbeat_hz; each carries the station's
// uptime since start() and the last sequence number received from the robot.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "trackstation/link/messages.hpp"

namespace ts::link::station {

class HeartbeatSchedule {
 public:
  explicit HeartbeatSchedule(double heartbeat_hz)
      : period_ms_(static_cast<std::uint64_t>(std::lround(1000.0 / std::max(heartbeat_hz, 0.1)))) {}

  void start(std::uint64_t now_ms) { start_ms_ = now_ms; }
  bool due(std::uint64_t now_ms) const { return now_ms - last_sent_ms_ >= period_ms_; }
  /// The heartbeat to send now (and counts it as sent).
  Heartbeat make(std::uint64_t now_ms, std::uint8_t last_seen_sequence) {
    last_sent_ms_ = now_ms;
    Heartbeat hb;
    hb.uptime_ms = static_cast<std::uint32_t>(now_ms - start_ms_);
    hb.last_seen_sequence = last_seen_sequence;
    return hb;
  }
  std::uint64_t period_ms() const { return period_ms_; }

 private:
  std::uint64_t period_ms_;
  std::uint64_t start_ms_ = 0, last_sent_ms_ = 0;
};

}  // namespace ts::link::station
