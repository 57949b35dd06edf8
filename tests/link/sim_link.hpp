#pragma once
// A simulated station <-> bridge <-> robot link for the upload tests and the link benchmark, built from
// the real framing: messages -> encode_message (COBS + CRC-32C + delimiter) -> bytes -> faults ->
// Deframer -> decode. Each direction is a serial line limited to bytes_per_s (0: unlimited) followed by a
// fixed one-way latency; frames stay in order. Fault knobs: frame loss and byte corruption (one bit
// flipped), both drawn from a seeded std::mt19937, so a run is reproducible from its seed.
// Simulated time in microseconds; the protocol objects see whole milliseconds. Test code: uses the heap.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/link/upload.hpp"

namespace ts::link::testing {

struct LinkFaults {
  double frame_loss = 0.0;            ///< probability that a frame is lost (radio)
  double byte_corruption = 0.0;       ///< probability that a byte has one bit flipped
  std::uint64_t latency_us = 10'000;  ///< one-way radio latency
  std::uint32_t bytes_per_s = 0;      ///< serial line rate (115200 baud 8N1 = 11520); 0 = unlimited
};

inline constexpr std::uint32_t kSerial115200BytesPerS = 11'520;  // 115200 baud, 10 bits per byte (8N1)

/// One direction of the link.
class SimChannel {
 public:
  SimChannel(const LinkFaults& faults, std::uint32_t seed) : faults_(faults), rng_(seed) {}

  /// Puts one wire frame (COBS bytes + delimiter) on the line at now_us; it is faulted now.
  void send(std::span<const std::uint8_t> wire, std::uint64_t now_us) {
    const std::uint64_t start = std::max(now_us, line_free_us_);
    line_free_us_ = start + line_time_us(wire.size());
    ++frames_sent_;
    if (unit_(rng_) < faults_.frame_loss) {
      ++frames_lost_;
      return;
    }
    std::vector<std::uint8_t> bytes(wire.begin(), wire.end());
    for (std::uint8_t& b : bytes) {
      if (faults_.byte_corruption > 0.0 && unit_(rng_) < faults_.byte_corruption) {
        b = static_cast<std::uint8_t>(b ^ (1u << (rng_() % 8)));
        ++bytes_corrupted_;
      }
    }
    in_flight_.push_back(Pending{line_free_us_ + faults_.latency_us, std::move(bytes)});
  }

  /// Calls on_bytes(span) for every frame that has arrived by now_us, in order.
  template <typename OnBytes>
  void deliver(std::uint64_t now_us, OnBytes&& on_bytes) {
    while (!in_flight_.empty() && in_flight_.front().arrival_us <= now_us) {
      const Pending p = std::move(in_flight_.front());
      in_flight_.pop_front();
      on_bytes(std::span<const std::uint8_t>(p.bytes));
    }
  }

  std::optional<std::uint64_t> next_arrival_us() const {
    if (in_flight_.empty()) return std::nullopt;
    return in_flight_.front().arrival_us;
  }
  /// When the line has finished sending everything queued so far.
  std::uint64_t line_free_us() const { return line_free_us_; }
  std::uint64_t line_time_us(std::size_t bytes) const {
    return faults_.bytes_per_s == 0 ? 0 : bytes * 1'000'000ull / faults_.bytes_per_s;
  }

  std::uint64_t frames_sent() const { return frames_sent_; }
  std::uint64_t frames_lost() const { return frames_lost_; }
  std::uint64_t bytes_corrupted() const { return bytes_corrupted_; }

 private:
  struct Pending {
    std::uint64_t arrival_us;
    std::vector<std::uint8_t> bytes;
  };
  LinkFaults faults_;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::uint64_t line_free_us_ = 0;
  std::deque<Pending> in_flight_;
  std::uint64_t frames_sent_ = 0, frames_lost_ = 0, bytes_corrupted_ = 0;
};

/// Encodes msg as a wire frame and sends it on channel.
template <typename Msg>
void send_message(SimChannel& channel, const Msg& msg, std::uint8_t source, std::uint8_t destination,
                  std::uint8_t& sequence, std::uint64_t now_us) {
  std::array<std::uint8_t, kMaxWireFrameSize> wire{};
  const auto n = encode_message(msg, source, destination, sequence++, wire);
  if (n) channel.send(std::span<const std::uint8_t>(wire).first(*n), now_us);
}

struct SimUploadResult {
  UploadSenderState sender_state = UploadSenderState::kBeginning;
  UploadFailure failure = UploadFailure::kNone;
  UploadReceiverState receiver_state = UploadReceiverState::kEmpty;
  double seconds = 0.0;  ///< simulated time from the first poll to the end of the upload
  UploadSenderStats stats;
  LinkCounters station_rx, robot_rx;
  std::uint64_t frames_lost = 0, bytes_corrupted = 0;
};

/// How the station feeds its serial port.
struct StationPacing {
  /// The station polls the sender while the bytes already queued for the line take at most this long to
  /// send: 0 = only when the line is idle (a chunk's send time is when it starts on the wire); a large
  /// value = it writes whatever the sender offers (the window) into the port's queue at once.
  std::uint64_t max_queued_us = 0;
};

/// Runs one upload from an UploadSender (station) to `receiver` (robot) over the simulated link until the
/// sender is done or failed, or max_seconds of simulated time passed.
inline SimUploadResult run_sim_upload(std::span<const TrajectorySampleWire> samples,
                                      std::uint16_t sample_time_ms, std::uint8_t upload_id,
                                      const UploadConfig& config, const LinkFaults& faults,
                                      std::uint32_t seed, UploadReceiver& receiver,
                                      double max_seconds = 600.0, StationPacing pacing = {}) {
  constexpr std::uint8_t kRobot = address::robot(0);
  SimChannel up(faults, seed * 2654435761u + 1u);    // station -> robot
  SimChannel down(faults, seed * 2246822519u + 7u);  // robot -> station
  auto sender = std::make_unique<UploadSender>(samples, sample_time_ms, upload_id, config);
  Deframer station_rx, robot_rx;
  std::uint8_t station_seq = 0, robot_seq = 0;
  const auto max_us = static_cast<std::uint64_t>(max_seconds * 1e6);
  auto finished = [&] {
    return sender->state() == UploadSenderState::kDone || sender->state() == UploadSenderState::kFailed;
  };

  std::uint64_t now = 0;
  while (!finished() && now <= max_us) {
    const auto now_ms = static_cast<std::uint32_t>(now / 1000);
    up.deliver(now, [&](std::span<const std::uint8_t> bytes) {
      robot_rx.feed(bytes, [&](const FrameView& f) {
        UploadReceiver::Reply reply;
        if (auto b = decode_message<UploadBegin>(f)) {
          reply = receiver.on_begin(*b);
        } else if (auto c = decode_message<UploadChunk>(f)) {
          reply = receiver.on_chunk(*c);
        }
        if (reply.ack) send_message(down, *reply.ack, kRobot, address::kStation, robot_seq, now);
        if (reply.result) send_message(down, *reply.result, kRobot, address::kStation, robot_seq, now);
      });
    });
    down.deliver(now, [&](std::span<const std::uint8_t> bytes) {
      station_rx.feed(bytes, [&](const FrameView& f) {
        if (auto a = decode_message<UploadAck>(f)) {
          sender->on_ack(*a, now_ms);
        } else if (auto r = decode_message<UploadResult>(f)) {
          sender->on_result(*r, now_ms);
        }
      });
    });
    sender->tick(now_ms);
    while (up.line_free_us() <= now + pacing.max_queued_us) {
      const auto out = sender->poll(now_ms);
      if (!out) break;
      if (out->type == MessageType::kUploadBegin) {
        send_message(up, out->begin, address::kStation, kRobot, station_seq, now);
      } else {
        send_message(up, out->chunk, address::kStation, kRobot, station_seq, now);
      }
    }
    // Next event: an arrival, the line becoming free, or the next millisecond (the sender's timers).
    std::uint64_t next = (now / 1000 + 1) * 1000;
    if (auto a = up.next_arrival_us()) next = std::min(next, *a);
    if (auto a = down.next_arrival_us()) next = std::min(next, *a);
    if (up.line_free_us() > now + pacing.max_queued_us) {
      next = std::min(next, up.line_free_us() - pacing.max_queued_us);
    }
    now = std::max(next, now + 1);
  }

  SimUploadResult r;
  r.sender_state = sender->state();
  r.failure = sender->failure();
  r.receiver_state = receiver.state();
  r.seconds = static_cast<double>(now) / 1e6;
  r.stats = sender->stats();
  r.station_rx = station_rx.counters();
  r.robot_rx = robot_rx.counters();
  r.frames_lost = up.frames_lost() + down.frames_lost();
  r.bytes_corrupted = up.bytes_corrupted() + down.bytes_corrupted();
  return r;
}

/// A smooth, seeded trajectory of n samples (a wandering curve; every float differs).
inline std::vector<TrajectorySampleWire> make_trajectory(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> turn(-0.5f, 0.5f);
  std::vector<TrajectorySampleWire> out(n);
  float x = 0, y = 0, theta = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const float v = 0.2f + 0.01f * static_cast<float>(k % 7);
    const float omega = turn(rng);
    out[k] = TrajectorySampleWire{x, y, theta, v, omega};
    x += 0.1f * v * std::cos(theta);
    y += 0.1f * v * std::sin(theta);
    theta += 0.1f * omega;
  }
  return out;
}

}  // namespace ts::link::testing
