#pragma once
// hal::SerialPort on UART0, PTB16 = UART0_RX and PTB17 = UART0_TX (ALT3): the OpenSDA debug
// interface's virtual COM port on the FRDM-K64F (the bridge's USB serial line to the station).
// 8N1 at the given rate from the 120 MHz core clock: SBR = clock / (16 baud), BRFA = the remaining
// 1/32 steps (115 200 baud: SBR 65, BRFA 3, 115 218 baud, 0.02 % fast).
//
// With the UART's FIFOs on (8 datawords each way on UART0, read from PFIFO at start-up): the TX
// interrupt comes when one byte is left in the TX FIFO and refills it from the TX ring (7 bytes an
// interrupt, not one), the RX interrupt when 6 bytes wait (RWFIFO), and the idle-line interrupt (S1 IDLE,
// C2 ILIE) takes the tail of a burst below that; the bookkeeping is uart_fifo.hpp's, host-tested.
//
// Context: write/read/writable from the main loop; the UART0 RX/TX interrupt moves bytes between the
// FIFOs and the two rings. One instance per image (the handler finds it through a static pointer).

#include <cstddef>
#include <cstdint>
#include <span>

#include "trackstation/firmware/hal/serial_port.hpp"
#include "trackstation/firmware/k64f/ring_buffer.hpp"

namespace ts::firmware::k64f {

/// UART0's own error counts (what the hardware flags).
struct UartCounters {
  std::uint32_t rx_ring_overflows = 0;     ///< bytes received while the RX ring was full (lost)
  std::uint32_t overruns = 0;              ///< OR seen: a byte arrived with the RX FIFO full (>= 1 lost each)
  std::uint32_t framing_errors = 0;        ///< FE seen: a byte with a 0 stop bit (kept: the CRC checks)
  std::uint32_t rx_underflow_flushes = 0;  ///< IDLE/OR/FE cleared from an empty RX FIFO: RXUF, FIFO flushed
  std::uint32_t interrupts = 0;            ///< UART0 status interrupts served (RX, TX and idle together)
};

class Uart0Serial final : public hal::SerialPort {
 public:
  explicit Uart0Serial(std::uint32_t baud) : baud_(baud) {}
  Uart0Serial(const Uart0Serial&) = delete;
  Uart0Serial& operator=(const Uart0Serial&) = delete;

  /// Pins, clock gate, baud rate, the FIFOs and their watermarks, receiver and transmitter on, RX and
  /// idle-line interrupts (priority 2).
  void start();

  std::size_t writable() const override { return tx_.free(); }
  std::size_t write(std::span<const std::uint8_t> bytes) override;
  std::size_t read(std::span<std::uint8_t> out) override;
  UartCounters counters() const;

  /// UART0 status interrupt: RDRF/IDLE -> the RX FIFO's bytes into the RX ring, TDRE -> the TX FIFO
  /// filled from the TX ring (uart_fifo_service).
  void on_interrupt();

 private:
  std::uint32_t baud_;
  RingBuffer<1024> rx_;
  RingBuffer<2048> tx_;
  std::uint32_t tx_depth_ = 1;  // TX FIFO depth in datawords (PFIFO), set by start()
  volatile std::uint32_t rx_ring_overflows_ = 0;
  volatile std::uint32_t overruns_ = 0;
  volatile std::uint32_t framing_errors_ = 0;
  volatile std::uint32_t rx_underflow_flushes_ = 0;
  volatile std::uint32_t interrupts_ = 0;
};

}  // namespace ts::firmware::k64f
