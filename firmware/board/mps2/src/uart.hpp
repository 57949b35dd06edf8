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

#include "trackstation/firmware/hal/byte_ring.hpp"
#include "trackstation/firmware/hal/serial_port.hpp"

namespace ts::firmware::mps2 {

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
  hal::ByteRing<1024> rx_;  // UART -> main loop
  hal::ByteRing<2048> tx_;  // main loop -> UART
  volatile std::uint32_t rx_bytes_ = 0, tx_bytes_ = 0, rx_ring_overruns_ = 0, hw_overruns_ = 0;
};

Uart0Port& uart0();

}  // namespace ts::firmware::mps2
