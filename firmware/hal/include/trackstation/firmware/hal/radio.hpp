#pragma once
// HAL: a packet radio of the nRF24L01+ class: payloads of at most 32 bytes, delimited and
// acknowledged by the radio itself (auto-ack with a bounded number of automatic retransmissions).
//
// Context: the main loop only. send() and receive() never block; a board backend moves payloads
// between its TX/RX FIFOs (3 deep on the nRF24L01+) and the chip from its IRQ handler.

#include <cstddef>
#include <cstdint>
#include <span>

namespace ts::firmware::hal {

inline constexpr std::size_t kRadioMaxPayload = 32;

/// The radio's own link health (what the chip reports: ARC_CNT and MAX_RT).
struct RadioCounters {
  std::uint32_t sent = 0;     ///< payloads handed to send() and accepted
  std::uint32_t retries = 0;  ///< automatic retransmissions
  std::uint32_t losses = 0;   ///< payloads given up after the last retransmission
  std::uint32_t dropped = 0;  ///< refused by send(): TX FIFO full
};

class Radio {
 public:
  virtual ~Radio() = default;
  /// Queues one payload (1..kRadioMaxPayload bytes) for transmission to the peer; false if the
  /// payload is too long or the TX FIFO is full (counted in dropped). Delivery is not confirmed
  /// here: retries and losses show in counters().
  virtual bool send(std::span<const std::uint8_t> payload) = 0;
  /// Copies the oldest received payload into out (which holds kRadioMaxPayload bytes) and returns
  /// its length; 0 when nothing is waiting.
  virtual std::size_t receive(std::span<std::uint8_t, kRadioMaxPayload> out) = 0;
  virtual RadioCounters counters() const = 0;
};

}  // namespace ts::firmware::hal
