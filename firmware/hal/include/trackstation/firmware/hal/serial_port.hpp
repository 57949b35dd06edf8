#pragma once
// HAL: a UART (the bridge's USB serial line to the station), 8N1, byte stream.
//
// Context: the main loop only (write and read are non-blocking; a board backend fills and drains
// fixed-capacity ring buffers from its UART interrupt). The caller owns the spans it passes.

#include <cstddef>
#include <cstdint>
#include <span>

namespace ts::firmware::hal {

class SerialPort {
 public:
  virtual ~SerialPort() = default;
  /// Free space in the transmit buffer [bytes]: a write of at most this many is taken whole.
  virtual std::size_t writable() const = 0;
  /// Queues bytes for transmission; returns how many were taken (fewer when the buffer is full).
  virtual std::size_t write(std::span<const std::uint8_t> bytes) = 0;
  /// Copies up to out.size() received bytes into out; returns the count (0 when none are waiting).
  virtual std::size_t read(std::span<std::uint8_t> out) = 0;
};

}  // namespace ts::firmware::hal
