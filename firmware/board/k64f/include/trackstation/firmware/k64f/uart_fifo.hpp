#pragma once
// The bookkeeping of Uart0Serial's interrupt handler with the UART's FIFOs on, free of register access so
// that the host build tests it (tests/firmware_cross/k64f_uart_fifo_test.cpp, against a model of the
// Kinetis UART's FIFO rules): the FIFO depth from PFIFO, the watermarks, and one interrupt's work:
//
//   RX: S1 read first; RDRF (RCFIFO reached RWFIFO's watermark), IDLE (the line went idle after a burst:
//       its tail, below the watermark, is not stranded), OR or FE: every byte RCFIFO counts is read from D
//       into the RX ring (the first read after the S1 read also clears IDLE, OR, NF, FE). A flag to clear
//       with nothing to read (the burst ended exactly on a watermark drain) makes the clearing read of D
//       an underflow (SFIFO RXUF), which leaves the FIFO's pointers misaligned: the receive FIFO is
//       flushed (CFIFO RXFLUSH) and RXUF cleared, as the reference manual prescribes.
//   TX: TDRE (TCFIFO at or below TWFIFO's watermark) with TIE on: the free part of the FIFO
//       (depth - TCFIFO, never more: a write to a full FIFO is lost, SFIFO TXOF) is filled from the TX
//       ring; once the ring is empty TIE goes off in the same interrupt (write() turns it on again).
//
// Register facts and their sources are in registers.hpp's UART FIFO block.
//
// Context: uart_fifo_service() runs in the UART0 status interrupt only (one producer/consumer side of
// each ring); the rest are pure functions. Port is the register access: the board's registers
// (uart0_serial.cpp) or a host model (the test).

#include <cstddef>
#include <cstdint>

#include "trackstation/firmware/k64f/registers.hpp"

namespace ts::firmware::k64f {

/// Depth in datawords of a PFIFO size code (TXFIFOSIZE [6:4], RXFIFOSIZE [2:0]): 0 is 1 (no FIFO,
/// the single data register), n = 1..6 is 2^(n+1) (4 ... 128); 7 is reserved (taken as 1).
constexpr std::uint32_t uart_fifo_depth(std::uint8_t size_code) {
  return size_code == 0 || size_code > 6 ? 1u : 2u << size_code;
}

/// The watermarks Uart0Serial programs for FIFOs of the given depths (datawords).
struct UartWatermarks {
  /// TWFIFO TXWATER: TDRE (the refill interrupt) once at most this many bytes are left in the TX
  /// FIFO. 1 with a FIFO: the interrupt comes with two characters still to send (the one in the
  /// FIFO and the one in the shifter, 174 us at 115 200 baud) and refills depth - 1 bytes; 0 without.
  std::uint8_t tx = 0;
  /// RWFIFO RXWATER: RDRF once at least this many bytes wait. depth - 2 with a FIFO (6 of 8): two
  /// more characters, plus the one in the shifter, fit before an overrun (261 us at 115 200 baud);
  /// 1 without. The tail of a burst below it is taken by the idle-line interrupt.
  std::uint8_t rx = 1;
};

constexpr UartWatermarks uart_watermarks(std::uint32_t tx_depth, std::uint32_t rx_depth) {
  UartWatermarks w;
  w.tx = tx_depth >= 4 ? 1 : 0;
  w.rx = static_cast<std::uint8_t>(rx_depth >= 4 ? rx_depth - 2 : 1);
  return w;
}

/// What one interrupt found (the handler adds it to the driver's counters).
struct UartServiceEvents {
  std::uint32_t rx_bytes = 0;              ///< bytes read from the RX FIFO
  std::uint32_t tx_bytes = 0;              ///< bytes written to the TX FIFO
  std::uint32_t rx_ring_overflows = 0;     ///< bytes read while the RX ring was full (lost)
  std::uint32_t overruns = 0;              ///< S1 OR seen: at least one byte lost in the hardware
  std::uint32_t framing_errors = 0;        ///< S1 FE seen: a byte in the FIFO had a 0 stop bit
  std::uint32_t rx_underflow_flushes = 0;  ///< a flag cleared from an empty FIFO: RXUF, FIFO flushed
};

/// One UART0 status interrupt's work (see the header comment). Port provides
///   std::uint8_t s1(), c2(), rcfifo(), tcfifo(), sfifo(), read_d();
///   void write_d(std::uint8_t), set_c2(std::uint8_t), flush_rx(), clear_sfifo(std::uint8_t w1c);
/// RxRing/TxRing: RingBuffer's push_from(n, get) -> taken, pop_to(max, put) -> count, and size().
template <typename Port, typename RxRing, typename TxRing>
UartServiceEvents uart_fifo_service(Port& port, RxRing& rx, TxRing& tx, std::uint32_t tx_depth) {
  using namespace reg::uart;
  UartServiceEvents e;
  const std::uint8_t s1 = port.s1();  // first: the flags' clearing sequences start with this read
  constexpr std::uint8_t kRxFlags = kS1Rdrf | kS1Idle | kS1Or | kS1Nf | kS1Fe | kS1Pf;
  if ((s1 & kRxFlags) != 0) {
    if ((s1 & kS1Or) != 0) ++e.overruns;
    if ((s1 & kS1Fe) != 0) ++e.framing_errors;  // which byte cannot be told: all are kept (the CRC checks)
    const std::uint32_t n = port.rcfifo();
    if (n == 0) {
      // A flag to clear and nothing to read: the clearing read of D underflows. Read it anyway (the flag
      // must go or the interrupt repeats); if a byte arrived since RCFIFO, it is simply that byte.
      const std::uint8_t b = port.read_d();
      if ((port.sfifo() & kSfifoRxuf) != 0) {
        port.clear_sfifo(kSfifoRxuf);  // w1c
        port.flush_rx();               // the underflow misaligned the FIFO's pointers
        ++e.rx_underflow_flushes;
      } else {
        e.rx_bytes = 1;
        if (rx.push_from(1, [b] { return b; }) == 0) e.rx_ring_overflows = 1;
      }
    } else {
      // Every byte the FIFO holds is read from D (the FIFO must empty below the watermark), the ones the
      // ring has no room for are lost and counted.
      const std::size_t kept = rx.push_from(n, [&port] { return port.read_d(); });
      for (std::size_t i = kept; i < n; ++i) static_cast<void>(port.read_d());
      e.rx_bytes = n;
      e.rx_ring_overflows = static_cast<std::uint32_t>(n - kept);
    }
  }
  const std::uint8_t c2 = port.c2();
  if ((c2 & kC2Tie) != 0 && (s1 & kS1Tdre) != 0) {
    const std::uint32_t count = port.tcfifo();
    const std::uint32_t room =
        count < tx_depth ? tx_depth - count : 0;  // never more: a full FIFO loses a write
    // S1 was read with TDRE set: the writes clear it once TCFIFO is above the watermark.
    e.tx_bytes = static_cast<std::uint32_t>(tx.pop_to(room, [&port](std::uint8_t b) { port.write_d(b); }));
    if (tx.size() == 0) port.set_c2(static_cast<std::uint8_t>(c2 & ~kC2Tie));  // all queued: TIE off
  }
  return e;
}

}  // namespace ts::firmware::k64f
