#pragma once
// A small station for the firmware tests: drives a HostSystem through its serial side with
// link/protocol framing, 1 ms at a time, and keeps what came back.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "trackstation/core/trajectory.hpp"
#include "trackstation/firmware/host_system.hpp"
#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/link/upload.hpp"
#include "wire_samples.hpp"

namespace ts::firmware::testing {

template <typename Msg>
struct Timed {
  std::uint32_t at_ms;
  std::uint8_t source;
  Msg msg;
};

class Station {
 public:
  /// greet: take the robot at once (greet()), as a station does before anything else. bridge: the
  /// system's bridge this station is wired to (its USB serial line).
  explicit Station(host::HostSystem& system, std::uint8_t robot = link::address::robot(0),
                   std::uint32_t station_id = 0x5EED0001u, bool greet_now = true, std::size_t bridge = 0)
      : system_(system), robot_(robot), station_id_(station_id), bridge_(bridge) {
    if (greet_now) {
      if (greet()) run_until([&] { return !statuses.empty(); }, 100);
      statuses.clear();  // the Status that follows the answer: the tests look at what comes after
    }
  }

  /// Hello with this station's id until the robot answers it: true when it assigned a session
  /// address (the source of every frame from then on), false when refused or unanswered.
  bool greet(std::uint32_t max_ms = 500) {
    refused_ = false;
    for (std::uint32_t waited = 0; waited < max_ms; waited += 50) {  // again every 50 ms (lost on the radio)
      send(link::Hello{link::kProtocolVersion, 0, 0, 0, 0, 0, station_id_, 0}, link::address::kBroadcast);
      if (run_until([&] { return source_ != link::address::kStation || refused_; }, 50)) break;
    }
    return source_ != link::address::kStation;
  }
  std::uint8_t source() const { return source_; }
  bool refused() const { return refused_; }
  std::uint32_t station_id() const { return station_id_; }

  /// Heartbeats to the robot every heartbeat_period_ms while true (as a session does).
  bool heartbeats = true;
  /// Called after every simulated millisecond (before the serial output is read).
  std::function<void()> on_step;
  std::uint32_t heartbeat_period_ms = 100;

  template <typename Msg>
  void send(const Msg& msg, std::optional<std::uint8_t> destination = std::nullopt) {
    std::array<std::uint8_t, link::kMaxWireFrameSize> wire{};
    const auto n = link::encode_message(msg, source_, destination.value_or(robot_), sequence_++, wire);
    ASSERT_TRUE(n.has_value());
    system_.serial_write(bridge_, std::span<const std::uint8_t>(wire).first(*n));
  }

  /// A frame of `type` with an arbitrary payload (for malformed ones), from `source`.
  void send_raw(link::MessageType type, std::span<const std::uint8_t> payload,
                std::optional<std::uint8_t> source = std::nullopt) {
    std::array<std::uint8_t, link::kMaxWireFrameSize> wire{};
    const link::Header header{link::kProtocolVersion, type, source.value_or(source_), robot_, sequence_++};
    const auto n = link::encode_frame(header, payload, wire);
    ASSERT_TRUE(n.has_value());
    system_.serial_write(bridge_, std::span<const std::uint8_t>(wire).first(*n));
  }

  void step() {
    const std::uint32_t now = system_.now_ms();
    if (heartbeats && now - last_heartbeat_ms_ >= heartbeat_period_ms) {
      last_heartbeat_ms_ = now;
      send(link::Heartbeat{now, last_robot_sequence_});
    }
    system_.advance_ms(1);
    if (on_step) on_step();
    receive();
  }

  /// Reads what the bridge sent since the last call (step() does; a second station on another
  /// bridge of the same system calls it from the first one's on_step).
  void receive() {
    std::array<std::uint8_t, 256> buffer{};
    for (;;) {
      const std::size_t n = system_.serial_read(bridge_, buffer);
      if (n == 0) break;
      deframer_.feed(std::span<const std::uint8_t>(buffer).first(n),
                     [this](const link::FrameView& f) { on_frame(f); });
    }
  }

  void run_ms(std::uint32_t ms) {
    for (std::uint32_t i = 0; i < ms; ++i) step();
  }
  /// Steps until pred() holds (true) or max_ms passed (false).
  bool run_until(const std::function<bool()>& pred, std::uint32_t max_ms) {
    for (std::uint32_t i = 0; i < max_ms; ++i) {
      if (pred()) return true;
      step();
    }
    return pred();
  }

  /// Uploads with link/protocol's UploadSender; true when the robot verified the hash.
  bool upload(std::span<const link::TrajectorySampleWire> samples, std::uint16_t ts_ms, std::uint8_t id,
              std::uint32_t max_ms = 60000) {
    link::UploadSender sender(samples, ts_ms, id);
    sender_ = &sender;
    const bool done = run_until(
        [&] {
          const std::uint32_t now = system_.now_ms();
          sender.tick(now);
          while (auto out = sender.poll(now)) {
            if (out->type == link::MessageType::kUploadBegin) {
              send(out->begin);
            } else {
              send(out->chunk);
            }
          }
          return sender.state() == link::UploadSenderState::kDone ||
                 sender.state() == link::UploadSenderState::kFailed;
        },
        max_ms);
    sender_ = nullptr;
    last_upload_stats = sender.stats();
    return done && sender.state() == link::UploadSenderState::kDone;
  }

  std::optional<link::RobotState> last_state() const {
    if (statuses.empty()) return std::nullopt;
    return statuses.back().msg.state;
  }

  std::vector<Timed<link::Hello>> hellos;
  std::vector<Timed<link::Heartbeat>> robot_heartbeats;
  std::vector<Timed<link::Status>> statuses;
  /// Every Status with its destination address, in order (not cleared with `statuses`).
  std::vector<std::pair<std::uint8_t, link::Status>> addressed_statuses;
  std::vector<Timed<link::Parameters>> parameters;
  std::vector<Timed<link::LinkStats>> link_stats;
  std::vector<Timed<link::UploadResult>> upload_results;
  /// Telemetry, merged from its two halves, in order of arrival of the second half.
  std::vector<link::TelemetrySample> telemetry;
  link::UploadSenderStats last_upload_stats;
  const link::LinkCounters& counters() const { return deframer_.counters(); }

 private:
  void on_frame(const link::FrameView& f) {
    const std::uint32_t now = system_.now_ms();
    if (f.header.source == robot_) last_robot_sequence_ = f.header.sequence;
    const std::uint8_t src = f.header.source;
    if (auto m = link::decode_message<link::Hello>(f)) {
      hellos.push_back({now, src, *m});
      if (src == robot_ && m->station_id == station_id_) {
        if (m->session_address == 0) {
          refused_ = true;
        } else {
          source_ = m->session_address;
        }
      }
    }
    if (auto m = link::decode_message<link::Heartbeat>(f)) robot_heartbeats.push_back({now, src, *m});
    if (auto m = link::decode_message<link::Status>(f)) {
      statuses.push_back({now, src, *m});
      addressed_statuses.push_back({f.header.destination, *m});
    }
    if (auto m = link::decode_message<link::Parameters>(f)) parameters.push_back({now, src, *m});
    if (auto m = link::decode_message<link::LinkStats>(f)) link_stats.push_back({now, src, *m});
    if (auto m = link::decode_message<link::UploadAck>(f)) {
      if (sender_) sender_->on_ack(*m, now);
    }
    if (auto m = link::decode_message<link::UploadResult>(f)) {
      upload_results.push_back({now, src, *m});
      if (sender_) sender_->on_result(*m, now);
    }
    if (auto m = link::decode_message<link::TelemetryPose>(f)) pose_[m->t_ms] = *m;
    if (auto m = link::decode_message<link::TelemetryControl>(f)) control_[m->t_ms] = *m;
    if (f.header.type == link::MessageType::kTelemetryPose ||
        f.header.type == link::MessageType::kTelemetryControl) {
      for (auto it = pose_.begin(); it != pose_.end();) {
        const auto c = control_.find(it->first);
        if (c == control_.end()) {
          ++it;
          continue;
        }
        telemetry.push_back(link::telemetry_sample(it->second, c->second));
        control_.erase(c);
        it = pose_.erase(it);
      }
    }
  }

  host::HostSystem& system_;
  std::uint8_t robot_;
  std::uint32_t station_id_;
  std::size_t bridge_;
  std::uint8_t source_ = link::address::kStation;  // the session address once the robot assigned one
  bool refused_ = false;
  link::Deframer deframer_;
  std::uint8_t sequence_ = 0;
  std::uint8_t last_robot_sequence_ = 0;
  std::uint32_t last_heartbeat_ms_ = 0;
  link::UploadSender* sender_ = nullptr;
  std::map<std::uint32_t, link::TelemetryPose> pose_;
  std::map<std::uint32_t, link::TelemetryControl> control_;
};

}  // namespace ts::firmware::testing
