#pragma once
// The handshake with one robot, and the detection of its restarts.
//
//   begin(now) -> Hello due at once, then every hello_retry_ms until the robot's Hello (done()).
//   report_timeout(now): true once, handshake_timeout_ms after begin() without the robot's Hello
//   (not while waiting after a transport error or reopen: the device may be slow to come back).
//
// A robot Hello after the handshake is a late answer to one of our Hellos (a retry crossed the first
// answer, or the robot's boot Hello completed the handshake) while any is outstanding and the last
// was sent less than handshake_timeout_ms ago; otherwise the robot said Hello by itself: it
// restarted. A restart whose boot Hello passed for an answer is told by the robot's next Heartbeat,
// whose uptime went back (on_robot_uptime).

#include <cstdint>
#include <optional>

namespace ts::link::station {

class Handshake {
 public:
  Handshake(std::uint32_t hello_retry_ms, std::uint32_t timeout_ms)
      : hello_retry_ms_(hello_retry_ms), timeout_ms_(timeout_ms) {}

  void begin(std::uint64_t now_ms);
  void hello_sent(std::uint64_t now_ms);
  bool hello_due(std::uint64_t now_ms) const { return !done_ && now_ms - last_hello_ms_ >= hello_retry_ms_; }
  bool done() const { return done_; }
  std::uint64_t last_hello_ms() const { return last_hello_ms_; }
  /// True once per begin(): the robot did not answer within the timeout.
  bool report_timeout(std::uint64_t now_ms);

  enum class RobotHello : std::uint8_t {
    kCompletes,  ///< the handshake is done
    kAnswer,     ///< a late answer to one of our Hellos: the same robot, nothing to do
    kRestart,    ///< a Hello nobody asked for: the robot restarted
  };
  RobotHello on_robot_hello(std::uint64_t now_ms);

  /// The transport failed: no handshake until it is back (and begin() again).
  void transport_lost() {
    done_ = false;
    after_reopen_ = true;
  }
  void transport_back() { after_reopen_ = true; }
  /// Whether the handshake just completed came after a transport error or reopen (asked once).
  bool take_after_reopen() {
    const bool a = after_reopen_;
    after_reopen_ = false;
    return a;
  }

  /// Forgets the robot's uptime (at the start, and after a restart told by its Hello).
  void forget_uptime() { robot_uptime_ms_.reset(); }
  /// The uptime in a robot Heartbeat: the previous one when it went back (a restart; not the
  /// 49.7-day wrap), else nullopt.
  std::optional<std::uint32_t> on_robot_uptime(std::uint32_t uptime_ms);

 private:
  std::uint32_t hello_retry_ms_, timeout_ms_;
  bool done_ = false;
  bool after_reopen_ = false;
  bool timeout_reported_ = false;
  std::uint32_t hellos_unanswered_ = 0;  // Hellos sent since begin() whose answers may still come
  std::uint64_t started_ms_ = 0, last_hello_ms_ = 0;
  std::optional<std::uint32_t> robot_uptime_ms_;
};

}  // namespace ts::link::station
