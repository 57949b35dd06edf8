#pragma once
// The bridge's serial side on the mps2-an386: CMSDK APB UART0 (QEMU: the first -serial, e.g.
// `-serial pty`), 8N1, interrupt driven. The RX interrupt moves each received byte into a 1 KiB ring,
// the TX interrupt feeds the UART from a 2 KiB ring (the capacities of the host backend's UART);
// the main loop sees only the non-blocking hal::SerialPort calls.
//
// Context: read/write/writable from the main loop; the rings are single-producer single-consumer
// between the main loop and the UART0 interrupt handlers (ts_mps2_uart0_rx_irq / _tx_irq), which
// are the only other users. One instance: uart0().

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "trackstation/firmware/hal/serial_port.hpp"

namespace ts::firmware::mps2 {

/// A fixed-capacity byte ring with one producer and one consumer in different contexts (main loop and
/// an interrupt handler on the same core). N is a power of two.
template <std::size_t N>
class SpscByteRing {
  static_assert((N & (N - 1)) == 0, "N must be a power of two");

 public:
  std::size_t size() const { return static_cast<std::size_t>(head_ - tail_); }
  std::size_t free() const { return N - size(); }
  bool push(std::uint8_t b) {
    const std::uint32_t head = head_;
    if (head - tail_ == N) return false;
    data_[head & (N - 1)] = b;
    asm volatile("" ::: "memory");  // the byte before the index that publishes it
    head_ = head + 1;
    return true;
  }
  bool pop(std::uint8_t& b) {
    const std::uint32_t tail = tail_;
    if (head_ == tail) return false;
    b = data_[tail & (N - 1)];
    asm volatile("" ::: "memory");
    tail_ = tail + 1;
    return true;
  }
  /// Producer side, many bytes: as many of `bytes` as fit (at most two memcpy, one index update).
  std::size_t push(std::span<const std::uint8_t> bytes) {
    const std::uint32_t head = head_;
    const std::size_t n = std::min<std::size_t>(bytes.size(), N - (head - tail_));
    if (n == 0) return 0;
    const std::size_t at = head & (N - 1);
    const std::size_t first = std::min(n, N - at);
    std::memcpy(data_.data() + at, bytes.data(), first);
    if (n > first) std::memcpy(data_.data(), bytes.data() + first, n - first);  // wrapped
    asm volatile("" ::: "memory");
    head_ = head + static_cast<std::uint32_t>(n);
    return n;
  }
  /// Consumer side, many bytes: up to out.size() (at most two memcpy, one index update). An empty ring,
  /// the main loop's common case, returns before any copy is set up (the copy is out of line).
  std::size_t pop(std::span<std::uint8_t> out) {
    const std::uint32_t tail = tail_;
    const std::uint32_t waiting = head_ - tail;
    if (waiting == 0 || out.empty()) return 0;
    return pop_waiting(out, tail, waiting);
  }

 private:
  [[gnu::noinline]] std::size_t pop_waiting(std::span<std::uint8_t> out, std::uint32_t tail,
                                            std::uint32_t waiting) {
    const std::size_t n = std::min<std::size_t>(out.size(), waiting);
    const std::size_t at = tail & (N - 1);
    const std::size_t first = std::min(n, N - at);
    std::memcpy(out.data(), data_.data() + at, first);
    if (n > first) std::memcpy(out.data() + first, data_.data(), n - first);  // wrapped
    asm volatile("" ::: "memory");
    tail_ = tail + static_cast<std::uint32_t>(n);
    return n;
  }

  std::array<std::uint8_t, N> data_{};
  volatile std::uint32_t head_ = 0;  // bytes pushed (producer's)
  volatile std::uint32_t tail_ = 0;  // bytes popped (consumer's)
};

/// UART0 health, counted by the interrupt handlers.
struct UartCounters {
  std::uint32_t rx_bytes = 0;
  std::uint32_t tx_bytes = 0;
  std::uint32_t rx_ring_overruns = 0;  ///< received bytes lost: the RX ring was full
  std::uint32_t hw_overruns = 0;       ///< the UART's own RX/TX overrun flags
};

class Uart0Port final : public hal::SerialPort {
 public:
  /// Programs the baud rate divider (PCLK / baud), enables RX, TX and their interrupts.
  void start(std::uint32_t baud);

  std::size_t writable() const override { return tx_.free(); }
  std::size_t write(std::span<const std::uint8_t> bytes) override;
  std::size_t read(std::span<std::uint8_t> out) override;

  UartCounters counters() const;

  // Interrupt handlers' work (called from the IRQ vectors only).
  void on_rx_irq();
  void on_tx_irq();
  void on_overflow_irq();

 private:
  SpscByteRing<1024> rx_;  // UART -> main loop
  SpscByteRing<2048> tx_;  // main loop -> UART
  volatile std::uint32_t rx_bytes_ = 0, tx_bytes_ = 0, rx_ring_overruns_ = 0, hw_overruns_ = 0;
};

Uart0Port& uart0();

}  // namespace ts::firmware::mps2
