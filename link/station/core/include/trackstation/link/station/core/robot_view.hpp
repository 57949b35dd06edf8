#pragma once
// What the station believes about the robot: its state and where that belief comes from (the latest
// news wins: a Status, or telemetry flags, which also cover a lost Status), its last Status, and
// whether it is still coming to rest after a run stopped early.
//
// Coming to rest: after Stop, an emergency stop or the failsafe the robot sends telemetry without the
// running flag until its wheels are at rest, and refuses SetParameters and UploadBegin until then.
// stopping(now): such a sample came less than three of its sample periods ago (the period from the
// samples' t_ms, at least 100 ms), and the ramp's last sample (flag at rest) has not come since.

#include <algorithm>
#include <cstdint>
#include <optional>

#include "trackstation/link/messages.hpp"
#include "trackstation/link/station/core/link_types.hpp"

namespace ts::link::station {

/// The state telemetry flags imply (finished, failsafe/e-stop -> aborted, running), if any.
std::optional<RobotState> state_from_flags(std::uint8_t flags);

class RobotView {
 public:
  /// true when the state changed.
  bool set_state(RobotState state, StateSource source) {
    const bool changed = state_ != state;
    state_ = state;
    source_ = source;
    return changed;
  }
  /// Nothing heard since a reconnect: the state is only "last known".
  void forget_source() { source_ = StateSource::kNone; }
  /// The robot restarted: nothing known of it any more (its next Status tells).
  void forget() { *this = RobotView{}; }
  void on_status(const Status& status) { status_ = status; }
  /// Telemetry flags of the sample at t_ms, received at now_ms (transport time).
  void on_telemetry(std::uint32_t t_ms, std::uint8_t flags, std::uint64_t now_ms);
  bool stopping(std::uint64_t now_ms) const {
    if (!last_stop_telemetry_ms_) return false;
    const std::uint64_t quiet_ms = 3 * std::max<std::uint64_t>(telemetry_period_ms_, 100);
    return now_ms - *last_stop_telemetry_ms_ < quiet_ms;
  }

  std::optional<Status> status() const { return status_; }
  std::optional<RobotState> state() const { return state_; }
  StateSource source() const { return source_; }
  std::uint8_t last_flags() const { return last_flags_; }

 private:
  std::optional<Status> status_;
  std::optional<RobotState> state_;
  StateSource source_ = StateSource::kNone;
  std::uint8_t last_flags_ = 0;
  std::optional<std::uint64_t> last_stop_telemetry_ms_;  // transport time of the last stop-ramp half
  std::optional<std::uint32_t> last_telemetry_t_ms_;
  std::uint32_t telemetry_period_ms_ = 0;  // t_ms between the last two samples (0: not known yet)
};

}  // namespace ts::link::station
