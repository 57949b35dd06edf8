#pragma once
// A request sent again every retry_ms until its answer comes (the owner drops it then), and given up
// timeout_ms after its first send. The payload is encoded once; every send gets a fresh header
// (sequence number), so the robot sees no false gaps.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"

namespace ts::link::station {

class RetriedRequest {
 public:
  template <typename Msg>
  static RetriedRequest of(const Msg& msg) {
    RetriedRequest r;
    r.type_ = Msg::kType;
    r.size_ = msg.encode(r.payload_).value_or(0);
    return r;
  }

  MessageType type() const { return type_; }
  std::span<const std::uint8_t> payload() const { return {payload_.data(), size_}; }
  /// Counts a send at now_ms.
  void sent(std::uint64_t now_ms) {
    if (sends_ == 0) first_sent_ms_ = now_ms;
    last_sent_ms_ = now_ms;
    ++sends_;
  }
  int sends() const { return sends_; }
  std::uint64_t last_sent_ms() const { return last_sent_ms_; }

  enum class Due : std::uint8_t { kNothing, kResend, kTimedOut };
  /// What is due at now_ms (a resend only while the transport is open).
  Due due(std::uint64_t now_ms, std::uint32_t retry_ms, std::uint32_t timeout_ms, bool open) const {
    if (now_ms - first_sent_ms_ >= timeout_ms) return Due::kTimedOut;
    if (open && now_ms - last_sent_ms_ >= retry_ms) return Due::kResend;
    return Due::kNothing;
  }

 private:
  MessageType type_{};
  std::array<std::uint8_t, kMaxPayloadSize> payload_{};
  std::size_t size_ = 0;
  std::uint64_t first_sent_ms_ = 0, last_sent_ms_ = 0;
  int sends_ = 0;
};

}  // namespace ts::link::station
