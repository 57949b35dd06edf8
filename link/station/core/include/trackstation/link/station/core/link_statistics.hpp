#pragma once
// The link's statistics (SessionStats): the deframer's counters, what was sent, per node (bridge and
// robot) frames, wire bytes and sequence loss from the node's own sequence numbers, round trips
// (request -> response, and the heartbeat echo), and rates over a window.
//
// CRC and framing errors cannot be attributed to a node (the header is not trusted), so they are
// counted once, in rx.

#include <array>
#include <cstdint>
#include <optional>

#include "trackstation/link/frame.hpp"
#include "trackstation/link/station/core/link_types.hpp"

namespace ts::link::station {

class LinkStatistics {
 public:
  LinkStatistics(std::uint8_t robot_address, std::uint32_t rate_window_ms)
      : robot_address_(robot_address), rate_window_ms_(rate_window_ms) {}

  const SessionStats& stats() const { return stats_; }
  /// The counters kept by the owner (telemetry, undecodable, link losses, ...).
  SessionStats& counters() { return stats_; }

  void set_rx(const LinkCounters& rx) { stats_.rx = rx; }
  /// A good frame: its node's counters; null for a frame from neither node (other_frames).
  NodeStats* on_frame(const FrameView& frame, std::uint64_t now_ms);
  /// A frame with `sequence` left the station at now_ms (for the heartbeat echo).
  void on_sent(std::uint8_t sequence, std::uint64_t now_ms) { tx_time_ms_[sequence] = now_ms; }
  void on_written(std::size_t bytes) {
    stats_.tx_bytes += bytes;
    ++stats_.tx_frames;
  }
  /// A response to a request sent at sent_ms.
  void note_rtt(NodeStats& node, std::uint64_t sent_ms, std::uint64_t now_ms);
  /// A node's heartbeat naming the station's frame `last_seen_sequence` as the last it saw.
  void note_echo(NodeStats& node, std::uint8_t last_seen_sequence, std::uint64_t now_ms);

  /// Starts a rate window at now_ms.
  void start_rates(std::uint64_t now_ms) { rate_window_start_ms_ = now_ms; }
  /// Closes the rate window when it is rate_window_ms long.
  void update_rates(std::uint64_t now_ms);

 private:
  std::uint8_t robot_address_;
  std::uint32_t rate_window_ms_;
  SessionStats stats_;
  SequenceTracker node_sequences_;
  LinkCounters bridge_seq_, robot_seq_;          // per-node sequence counters
  std::array<std::uint64_t, 256> tx_time_ms_{};  // by sequence: when it was sent
  std::optional<std::uint8_t> last_echo_robot_, last_echo_bridge_;
  std::uint64_t rate_window_start_ms_ = 0;
  std::uint64_t rate_rx_bytes_ = 0, rate_rx_frames_ = 0, rate_tx_bytes_ = 0;
  std::uint64_t rate_bridge_[2] = {0, 0}, rate_robot_[2] = {0, 0};  // frames, bytes at window start
};

}  // namespace ts::link::station
