// The FRDM-K64F UART0 driver's FIFO bookkeeping (firmware/board/k64f/.../uart_fifo.hpp) on the host,
// against a model of the Kinetis UART's FIFO rules as registers.hpp's UART FIFO block states them: RDRF
// while RCFIFO >= RXWATER, TDRE while TCFIFO <= TXWATER, IDLE after a character once the line is idle, the
// flags cleared by an S1 read then a D read, a D read from an empty FIFO an underflow (RXUF) that
// misaligns the FIFO until RXFLUSH, a write to a full TX FIFO lost (TXOF), a character arriving at a full
// RX FIFO lost (OR). The model is this test's reading of those rules, not the silicon: what it checks is
// the driver's side (every byte delivered once and in order, the counters right, no flag left to
// re-interrupt, fewer interrupts than bytes).
#include <gtest/gtest.h>

#include <cstdint>
#include <deque>
#include <vector>

#include "trackstation/firmware/hal/byte_ring.hpp"
#include "trackstation/firmware/k64f/uart_fifo.hpp"

namespace ts::firmware::k64f {
namespace {

using namespace reg::uart;

class KinetisUartModel {
 public:
  KinetisUartModel(std::size_t depth, UartWatermarks w) : depth_(depth), w_(w) {}

  // --- The line side.
  /// A character completes reception (with a framing error if framing_error).
  void receive(std::uint8_t b, bool framing_error = false) {
    received_since_idle_ = true;
    if (rx_.size() == depth_) {
      or_ = true;  // lost
      return;
    }
    rx_.push_back(b);
    if (framing_error) fe_ = true;
  }
  /// The line has been idle for a character since the last stop bit.
  void line_idle() {
    if (received_since_idle_) idle_ = true;
    received_since_idle_ = false;
  }
  /// One character leaves the TX FIFO for the wire; false when there was none.
  bool shift_out() {
    if (tx_.empty()) return false;
    wire.push_back(tx_.front());
    tx_.pop_front();
    return true;
  }
  bool rdrf() const { return rx_.size() >= w_.rx; }
  bool tdre() const { return tx_.size() <= w_.tx; }
  /// The UART0 status interrupt request: RIE and ILIE always on in the driver, TIE as C2 says.
  bool interrupt_pending() const { return rdrf() || idle_ || ((c2_ & kC2Tie) != 0 && tdre()); }

  // --- The register side (uart_fifo_service's Port).
  std::uint8_t s1() {
    std::uint8_t v = 0;
    if (tdre()) v |= kS1Tdre;
    if (rdrf()) v |= kS1Rdrf;
    if (idle_) v |= kS1Idle;
    if (or_) v |= kS1Or;
    if (fe_) v |= kS1Fe;
    armed_ = v & (kS1Idle | kS1Or | kS1Fe);  // the first step of their clearing sequence
    return v;
  }
  std::uint8_t c2() const { return c2_; }
  void set_c2(std::uint8_t v) { c2_ = v; }
  std::uint8_t rcfifo() const { return static_cast<std::uint8_t>(misaligned_ ? 0x5A : rx_.size()); }
  std::uint8_t tcfifo() const { return static_cast<std::uint8_t>(tx_.size()); }
  std::uint8_t sfifo() const { return rxuf_ ? kSfifoRxuf : 0; }
  std::uint8_t read_d() {
    if ((armed_ & kS1Idle) != 0) idle_ = false;
    if ((armed_ & kS1Or) != 0) or_ = false;
    if ((armed_ & kS1Fe) != 0) fe_ = false;
    armed_ = 0;
    if (rx_.empty() || misaligned_) {
      rxuf_ = true;
      misaligned_ = true;  // until a flush: the FIFO's pointers no longer agree
      ++underflows;
      return 0xEE;
    }
    const std::uint8_t b = rx_.front();
    rx_.pop_front();
    return b;
  }
  void write_d(std::uint8_t b) {
    if (tx_.size() == depth_) {
      ++tx_overflows;  // TXOF: lost
      return;
    }
    tx_.push_back(b);
  }
  void flush_rx() {
    rx_.clear();
    misaligned_ = false;
  }
  void clear_sfifo(std::uint8_t w1c) {
    if ((w1c & kSfifoRxuf) != 0) rxuf_ = false;
  }

  bool misaligned() const { return misaligned_; }
  bool any_rx_flag() const { return idle_ || or_ || fe_ || rxuf_; }

  std::vector<std::uint8_t> wire;  // what the transmitter sent
  int underflows = 0;              // D reads from an empty (or misaligned) FIFO
  int tx_overflows = 0;            // writes to a full TX FIFO

 private:
  std::size_t depth_;
  UartWatermarks w_;
  std::deque<std::uint8_t> rx_, tx_;
  bool idle_ = false, or_ = false, fe_ = false, rxuf_ = false, misaligned_ = false;
  bool received_since_idle_ = false;
  std::uint8_t armed_ = 0;
  std::uint8_t c2_ = 0;
};

/// The driver on the model: the interrupt served while it is requested (as the NVIC would), the events
/// summed like Uart0Serial's counters.
template <std::size_t RxN = 1024, std::size_t TxN = 2048>
struct Driver {
  static constexpr std::size_t kDepth = 8;  // UART0's FIFOs
  KinetisUartModel uart{kDepth, uart_watermarks(kDepth, kDepth)};
  hal::ByteRing<RxN> rx;
  hal::ByteRing<TxN> tx;
  UartServiceEvents total;
  int interrupts = 0;

  void serve() {
    for (int guard = 0; uart.interrupt_pending(); ++guard) {
      ASSERT_LT(guard, 100) << "the interrupt request is never cleared";
      ++interrupts;
      const UartServiceEvents e = uart_fifo_service(uart, rx, tx, kDepth);
      total.rx_bytes += e.rx_bytes;
      total.tx_bytes += e.tx_bytes;
      total.rx_ring_overflows += e.rx_ring_overflows;
      total.overruns += e.overruns;
      total.framing_errors += e.framing_errors;
      total.rx_underflow_flushes += e.rx_underflow_flushes;
    }
  }
  /// Uart0Serial::write: into the TX ring, TIE on.
  void write(const std::vector<std::uint8_t>& bytes) {
    ASSERT_EQ(tx.push(std::span<const std::uint8_t>(bytes)), bytes.size());
    uart.set_c2(static_cast<std::uint8_t>(uart.c2() | kC2Tie));
    serve();
  }
  /// The line sends until the TX FIFO is empty, the interrupt refilling it as it asks.
  void transmit_all() {
    serve();
    while (uart.shift_out()) serve();
  }
  /// The line delivers `burst`, the interrupt served after each character, then goes idle (and is served).
  void receive_burst(const std::vector<std::uint8_t>& burst) {
    for (const auto b : burst) {
      uart.receive(b);
      serve();
    }
    idle();
  }
  void idle() {
    uart.line_idle();
    serve();
  }
  std::vector<std::uint8_t> take_rx() {
    std::vector<std::uint8_t> out(rx.size());
    out.resize(rx.pop(std::span<std::uint8_t>(out)));
    return out;
  }
};

std::vector<std::uint8_t> bytes(std::size_t n, std::uint8_t first = 0) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(first + i);
  return v;
}

TEST(K64fUartFifo, PfifoSizeCodesAreTheirDepths) {
  EXPECT_EQ(uart_fifo_depth(0), 1u);  // no FIFO: the data register alone
  EXPECT_EQ(uart_fifo_depth(1), 4u);
  EXPECT_EQ(uart_fifo_depth(2), 8u);  // UART0 and UART1 of the K64
  EXPECT_EQ(uart_fifo_depth(3), 16u);
  EXPECT_EQ(uart_fifo_depth(6), 128u);
  EXPECT_EQ(uart_fifo_depth(7), 1u);  // reserved
}

TEST(K64fUartFifo, WatermarksLeaveTwoCharactersOfMarginAndFallBackWithoutAFifo) {
  const UartWatermarks w = uart_watermarks(8, 8);
  EXPECT_EQ(w.tx, 1);  // refill with one byte left in the FIFO (and one in the shifter)
  EXPECT_EQ(w.rx, 6);  // two more fit before an overrun
  const UartWatermarks none = uart_watermarks(1, 1);
  EXPECT_EQ(none.tx, 0);
  EXPECT_EQ(none.rx, 1);  // one interrupt per byte, as without the FIFO
}

// One 31-byte frame (a telemetry frame to the station): 5 interrupts (8, then 7, 7, 7 at the watermark,
// then the last 2 with TIE off in the same interrupt), not 32.
TEST(K64fUartFifo, AFrameLeavesInOrderWithAFifthOfTheInterrupts) {
  Driver<> d;
  const auto frame = bytes(31, 0x40);
  d.write(frame);
  d.transmit_all();
  EXPECT_EQ(d.uart.wire, frame);
  EXPECT_EQ(d.uart.tx_overflows, 0);
  EXPECT_EQ(d.interrupts, 5);
  EXPECT_EQ(d.uart.c2() & kC2Tie, 0) << "TIE left on with nothing to send";
  EXPECT_FALSE(d.uart.interrupt_pending());
}

// Frames written while the FIFO is still sending (the bridge's two telemetry frames per 10 ms): all bytes
// once, in order, never a write to a full FIFO.
TEST(K64fUartFifo, WritesWhileSendingKeepOrderAndNeverOverfillTheFifo) {
  Driver<> d;
  std::vector<std::uint8_t> sent;
  for (int frame = 0; frame < 20; ++frame) {
    const auto b =
        bytes(static_cast<std::size_t>(5 + (frame * 7) % 29), static_cast<std::uint8_t>(frame * 31));
    d.write(b);
    sent.insert(sent.end(), b.begin(), b.end());
    for (int i = 0; i < frame % 6; ++i) {  // the line sends a few characters before the next write
      d.uart.shift_out();
      d.serve();
    }
  }
  d.transmit_all();
  EXPECT_EQ(d.uart.wire, sent);
  EXPECT_EQ(d.uart.tx_overflows, 0);
  EXPECT_EQ(d.total.tx_bytes, sent.size());
  EXPECT_LT(d.interrupts * 4, static_cast<int>(sent.size()));  // well under one interrupt per byte
}

// A 16-byte frame from the station: RDRF at 6 and 12, the last 4 by the idle-line interrupt.
TEST(K64fUartFifo, ABurstsTailBelowTheWatermarkIsTakenAtTheIdleLine) {
  Driver<> d;
  const auto frame = bytes(16, 0x10);
  for (const auto b : frame) {
    d.uart.receive(b);
    d.serve();
  }
  EXPECT_EQ(d.rx.size(), 12u) << "the tail waits for the idle line";
  d.idle();
  EXPECT_EQ(d.take_rx(), frame);
  EXPECT_EQ(d.interrupts, 3);
  EXPECT_EQ(d.uart.underflows, 0);
  EXPECT_EQ(d.total.rx_underflow_flushes, 0u);
  EXPECT_FALSE(d.uart.any_rx_flag());
}

// A burst that ends on a watermark drain leaves IDLE to clear with nothing to read: the clearing read
// underflows, the FIFO is flushed and RXUF cleared, and the next burst arrives intact.
TEST(K64fUartFifo, IdleWithAnEmptyFifoIsClearedByTheUnderflowReadAndAFlush) {
  Driver<> d;
  const auto first = bytes(12, 0x20);
  d.receive_burst(first);
  EXPECT_EQ(d.take_rx(), first) << "the underflow's garbage byte must not reach the ring";
  EXPECT_EQ(d.total.rx_underflow_flushes, 1u);
  EXPECT_EQ(d.uart.underflows, 1);
  EXPECT_FALSE(d.uart.misaligned());
  EXPECT_FALSE(d.uart.any_rx_flag());
  const auto second = bytes(3, 0x90);
  d.receive_burst(second);
  EXPECT_EQ(d.take_rx(), second);
  EXPECT_EQ(d.total.rx_underflow_flushes, 1u);
}

// Interrupts held off (a long higher-priority handler): the FIFO fills, 3 characters are lost, OR is
// counted once and cleared, the 8 in the FIFO are delivered.
TEST(K64fUartFifo, AnOverrunIsCountedAndClearedAndTheFifosBytesKept) {
  Driver<> d;
  const auto burst = bytes(11, 0x30);
  for (const auto b : burst) d.uart.receive(b);  // no interrupt served meanwhile
  d.serve();
  EXPECT_EQ(d.take_rx(), bytes(8, 0x30));
  EXPECT_EQ(d.total.overruns, 1u);
  d.idle();
  EXPECT_FALSE(d.uart.any_rx_flag());
  EXPECT_FALSE(d.uart.misaligned());
}

// The main loop not reading: the RX ring (8 bytes here) keeps the oldest, the rest are counted lost.
TEST(K64fUartFifo, BytesBeyondAFullRxRingAreCountedOneByOne) {
  Driver<8> d;
  d.receive_burst(bytes(13, 0x50));
  EXPECT_EQ(d.take_rx(), bytes(8, 0x50));
  EXPECT_EQ(d.total.rx_ring_overflows, 5u);
  EXPECT_EQ(d.total.rx_bytes, 13u);
}

// A byte with a 0 stop bit: counted; all bytes are kept (which one it was cannot be told with the FIFO;
// the frame's CRC-32C decides).
TEST(K64fUartFifo, AFramingErrorIsCountedAndTheBytesKept) {
  Driver<> d;
  const auto burst = bytes(9, 0x60);
  for (std::size_t i = 0; i < burst.size(); ++i) {
    d.uart.receive(burst[i], i == 4);
    d.serve();
  }
  d.idle();
  EXPECT_EQ(d.take_rx(), burst);
  EXPECT_EQ(d.total.framing_errors, 1u);
  EXPECT_FALSE(d.uart.any_rx_flag());
}

// Both directions at once, the station's frame arriving while the bridge's go out.
TEST(K64fUartFifo, FullDuplexKeepsBothStreams) {
  Driver<> d;
  const auto out = bytes(62, 0x01);
  const auto in = bytes(16, 0xA0);
  d.write(out);
  std::size_t next_in = 0;
  while (d.uart.shift_out() || next_in < in.size()) {
    if (next_in < in.size()) d.uart.receive(in[next_in++]);
    d.serve();
  }
  d.idle();
  EXPECT_EQ(d.uart.wire, out);
  EXPECT_EQ(d.take_rx(), in);
  EXPECT_EQ(d.uart.tx_overflows, 0);
  EXPECT_EQ(d.uart.underflows, 0);
}

/// The eDMA channel as the pump drives it: start() hands it a run of the ring, deliver() moves the run's
/// bytes to the line as the UART's requests would (all of them: the FIFO keeps asking) and raises the
/// completion, which the "interrupt" passes back to the pump.
struct DmaModel {
  const std::uint8_t* from = nullptr;
  std::size_t n = 0;
  int starts = 0;
  void start(const std::uint8_t* f, std::size_t count) {
    ASSERT_EQ(n, 0u) << "a transfer started while one is in flight";
    ASSERT_GT(count, 0u);
    from = f;
    n = count;
    ++starts;
  }
  template <typename Ring>
  void deliver(UartTxDmaPump& pump, Ring& ring, std::vector<std::uint8_t>& wire) {
    if (n == 0) return;
    wire.insert(wire.end(), from, from + n);  // read in place, at completion time: nothing overwrote it
    n = 0;
    ASSERT_GT(pump.complete(ring, *this), 0u);
  }
};

// Frames written while earlier ones are on the line, through a 16-byte ring so that runs end at the wrap
// and the ring fills while a run is in flight: every byte once and in order, one transfer per run, and the
// run's bytes never overwritten before the DMA read them.
TEST(K64fUartTxDma, RunsOfTheRingGoOutInOrderAcrossTheWrapWithoutOverwrites) {
  hal::ByteRing<16> ring;
  UartTxDmaPump pump;
  DmaModel dma;
  std::vector<std::uint8_t> sent, wire;
  std::uint8_t next = 0;
  for (int frame = 0; frame < 60; ++frame) {
    std::vector<std::uint8_t> f(static_cast<std::size_t>(1 + (frame * 5) % 13));
    for (auto& b : f) b = next++;
    const std::size_t taken = ring.push(std::span<const std::uint8_t>(f));  // Uart0Serial::write
    sent.insert(sent.end(), f.begin(), f.begin() + static_cast<std::ptrdiff_t>(taken));
    pump.kick(ring, dma);
    if (frame % 3 != 0) dma.deliver(pump, ring, wire);  // sometimes the line is still busy at the next write
  }
  while (pump.in_flight() != 0) dma.deliver(pump, ring, wire);
  EXPECT_EQ(wire, sent);
  EXPECT_EQ(ring.size(), 0u);
  EXPECT_LT(dma.starts, static_cast<int>(sent.size()) / 3) << "a transfer per run, not per byte";
}

// Nothing to send: no transfer; a kick while one is in flight starts nothing (the completion does).
TEST(K64fUartTxDma, AKickStartsOnlyWhenIdleAndSomethingWaits) {
  hal::ByteRing<16> ring;
  UartTxDmaPump pump;
  DmaModel dma;
  EXPECT_FALSE(pump.kick(ring, dma));
  const std::vector<std::uint8_t> a{1, 2, 3}, b{4, 5};
  ring.push(std::span<const std::uint8_t>(a));
  EXPECT_TRUE(pump.kick(ring, dma));
  EXPECT_EQ(pump.in_flight(), 3u);
  ring.push(std::span<const std::uint8_t>(b));
  EXPECT_FALSE(pump.kick(ring, dma));
  std::vector<std::uint8_t> wire;
  dma.deliver(pump, ring, wire);  // completes a, starts b
  EXPECT_EQ(pump.in_flight(), 2u);
  dma.deliver(pump, ring, wire);
  EXPECT_EQ(pump.in_flight(), 0u);
  EXPECT_EQ(wire, (std::vector<std::uint8_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(dma.starts, 2);
}

}  // namespace
}  // namespace ts::firmware::k64f
