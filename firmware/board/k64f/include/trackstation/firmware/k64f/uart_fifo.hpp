#pragma once
// The bookkeeping of Uart0Serial's interrupt handlers with the UART's FIFOs on, free of register access so
// that the host build tests it (tests/firmware_cross/k64f_uart_fifo_test.cpp, against a model of the
// Kinetis UART's FIFO rules and of the eDMA transfers): the FIFO depth from PFIFO, the watermarks, and:
//
//   RX (uart_fifo_receive): S1 read first; RDRF (RCFIFO reached RWFIFO's watermark), IDLE (the line went
//       idle after a burst: its tail, below the watermark, is not stranded), OR or FE: every byte RCFIFO
//       counts is read from D into the RX ring (the first read after the S1 read also clears IDLE, OR, NF,
//       FE). A flag to clear with nothing to read (the burst ended exactly on a watermark drain) makes the
//       clearing read of D an underflow (SFIFO RXUF), which leaves the FIFO's pointers misaligned: RXUF is
//       cleared and the receive FIFO flushed (CFIFO RXFLUSH), as NXP's driver for the part does.
//   TX by eDMA (UartTxDmaPump, Uart0Serial's default): TDRE requests DMA transfers of one byte each from
//       the TX ring in place; one transfer per contiguous run of the ring, one completion interrupt each.
//   TX by the CPU (uart_fifo_service, Uart0Tx::kInterrupt): TDRE (TCFIFO at or below TWFIFO's watermark)
//       with TIE on: the free part of the FIFO (depth - TCFIFO, never more: a write to a full FIFO is lost,
//       SFIFO TXOF) is filled from the TX ring; once the ring is empty TIE goes off in the same interrupt
//       (write() turns it on again).
//
// Register facts and their sources are in registers.hpp's UART FIFO block.
//
// Context: uart_fifo_receive() / uart_fifo_service() run in the UART0 status interrupt only (one
// producer/consumer side of each ring); UartTxDmaPump as its comment says; the rest are pure functions.
// Port and Dma are the register access: the board's registers (uart0_serial.cpp) or host models (the test).

#include <cstddef>
#include <cstdint>
#include <span>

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

/// The receive half of one UART0 status interrupt (see the header comment). Port provides
///   std::uint8_t s1(), rcfifo(), sfifo(), read_d(); void flush_rx(), clear_sfifo(std::uint8_t w1c);
/// RxRing: hal::ByteRing's push_from(n, get) -> taken. s1: the S1 value the interrupt read first.
template <typename Port, typename RxRing>
void uart_fifo_receive(Port& port, RxRing& rx, std::uint8_t s1, UartServiceEvents& e) {
  using namespace reg::uart;
  constexpr std::uint8_t kRxFlags = kS1Rdrf | kS1Idle | kS1Or | kS1Nf | kS1Fe | kS1Pf;
  if ((s1 & kRxFlags) == 0) return;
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
    return;
  }
  // Every byte the FIFO holds is read from D (the FIFO must empty below the watermark), the ones the ring
  // has no room for are lost and counted.
  const std::size_t kept = rx.push_from(n, [&port] { return port.read_d(); });
  for (std::size_t i = kept; i < n; ++i) static_cast<void>(port.read_d());
  e.rx_bytes = n;
  e.rx_ring_overflows = static_cast<std::uint32_t>(n - kept);
}

/// One UART0 status interrupt with the TX FIFO refilled by the CPU (see the header comment): S1 read,
/// the receive half, then the TX refill. Port adds to uart_fifo_receive's
///   std::uint8_t c2(), tcfifo(); void write_d(std::uint8_t), set_c2(std::uint8_t);
/// TxRing: hal::ByteRing's pop_to(max, put) -> count and size().
template <typename Port, typename RxRing, typename TxRing>
UartServiceEvents uart_fifo_service(Port& port, RxRing& rx, TxRing& tx, std::uint32_t tx_depth) {
  using namespace reg::uart;
  UartServiceEvents e;
  const std::uint8_t s1 = port.s1();  // first: the flags' clearing sequences start with this read
  uart_fifo_receive(port, rx, s1, e);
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

/// UART0's transmitter fed by eDMA instead (Uart0Serial's default): with C5 TDMAS and C2 TIE set, TDRE
/// (TCFIFO at or below TXWATER) requests a DMA transfer of one byte from the TX ring into D instead of an
/// interrupt, so the FIFO is kept full without the CPU. The pump hands the DMA the oldest contiguous run of
/// the ring (read in place, no copy; a run ends at the ring's wrap), removes it from the ring when the
/// major loop completes and starts the next run from that completion interrupt. One DMA interrupt per run
/// (about one per frame to the station), not per byte or per FIFO refill.
///
/// Context: kick() from the main loop with interrupts masked (after write() queued bytes) and from the
/// completion interrupt; complete() from the completion interrupt only. Dma provides
/// start(const std::uint8_t* from, std::size_t n) (the board: the TCD's SADDR and CITER/BITER, then SERQ).
class UartTxDmaPump {
 public:
  /// The longest run one transfer takes: CITER/BITER hold 15 bits with channel linking off.
  static constexpr std::size_t kMaxRun = 0x7FFF;

  /// Starts a transfer of the ring's oldest run unless one is in flight or nothing waits; true if started.
  template <typename Ring, typename Dma>
  bool kick(Ring& ring, Dma& dma) {
    if (in_flight_ != 0) return false;
    const auto run = ring.front_run();
    if (run.empty()) return false;
    in_flight_ = run.size() < kMaxRun ? run.size() : kMaxRun;
    dma.start(run.data(), in_flight_);
    return true;
  }
  /// The transfer in flight has completed: its bytes leave the ring, the next run starts. Returns the
  /// bytes the completed transfer moved.
  template <typename Ring, typename Dma>
  std::size_t complete(Ring& ring, Dma& dma) {
    const std::size_t moved = in_flight_;
    ring.consume(moved);
    in_flight_ = 0;
    kick(ring, dma);
    return moved;
  }
  /// Bytes handed to the DMA and not yet completed (0: idle).
  std::size_t in_flight() const { return in_flight_; }

 private:
  std::size_t in_flight_ = 0;
};

}  // namespace ts::firmware::k64f
