#include "trackstation/firmware/k64f/uart0_serial.hpp"

#include "trackstation/firmware/k64f/arithmetic.hpp"
#include "trackstation/firmware/k64f/registers.hpp"
#include "trackstation/firmware/k64f/system.hpp"
#include "trackstation/firmware/k64f/uart_fifo.hpp"

namespace ts::firmware::k64f {
namespace {
Uart0Serial* g_uart0 = nullptr;
constexpr std::uintptr_t kUart = reg::uart::kUart0;
}  // namespace

using namespace reg;

void Uart0Serial::start() {
  g_uart0 = this;
  r32(sim::kScgc4) |= sim::kScgc4Uart0;
  r32(port::pcr(port::kPortB, 16)) =
      port::pcr_mux(3) | port::kPcrPe | port::kPcrPs;                   // RX, pulled up when idle
  r32(port::pcr(port::kPortB, 17)) = port::pcr_mux(3) | port::kPcrDse;  // TX

  r8(kUart + uart::kC2) = 0;  // transmitter and receiver off while configuring (PFIFO's enables need it)
  const UartDivisors d = uart_divisors(kCoreClockHz, baud_);
  if (d.sbr == 0) return;  // a rate the UART cannot make: leave it off
  r8(kUart + uart::kBdh) = static_cast<std::uint8_t>((d.sbr >> 8) & 0x1Fu);
  r8(kUart + uart::kBdl) = static_cast<std::uint8_t>(d.sbr & 0xFFu);  // takes effect on this write
  r8(kUart + uart::kC4) = static_cast<std::uint8_t>((r8(kUart + uart::kC4) & ~0x1Fu) | d.brfa);
  // 8 data bits, no parity, one stop bit; the idle line counted from the stop bit (IDLE means a whole
  // idle character after the last byte, not the trailing 1 bits of it).
  r8(kUart + uart::kC1) = uart::kC1Ilt;

  // The FIFOs (depths read from PFIFO: 8 and 8 on UART0), their watermarks, then the flush the enables
  // require.
  const std::uint8_t pfifo = r8(kUart + uart::kPfifo);
  tx_depth_ =
      uart_fifo_depth(static_cast<std::uint8_t>((pfifo >> uart::kPfifoTxSizeShift) & uart::kPfifoSizeMask));
  const std::uint32_t rx_depth = uart_fifo_depth(static_cast<std::uint8_t>(pfifo & uart::kPfifoSizeMask));
  const UartWatermarks w = uart_watermarks(tx_depth_, rx_depth);
  r8(kUart + uart::kPfifo) = uart::kPfifoTxfe | uart::kPfifoRxfe;  // the size fields are read-only
  r8(kUart + uart::kTwfifo) = w.tx;
  r8(kUart + uart::kRwfifo) = w.rx;
  r8(kUart + uart::kCfifo) = uart::kCfifoTxflush | uart::kCfifoRxflush;

  std::uint8_t c2 = uart::kC2Te | uart::kC2Re | uart::kC2Rie | uart::kC2Ilie;
  if (tx_mode_ == Uart0Tx::kDma) {
    // The channel's fixed part: one byte per request (the UART's TDRE), from the ring forwards into D; at
    // the major loop's end the request is disabled (DREQ) and the completion interrupt raised. The source
    // address and the count are the run's (Uart0TxDma::start).
    r32(sim::kScgc6) |= dma::kSimScgc6Dmamux;
    r32(dma::kSimScgc7) |= dma::kSimScgc7Dma;
    const std::uintptr_t t = dma::tcd(kUart0TxDmaChannel);
    r32(t + dma::kTcdDaddr) = kUart + uart::kD;
    dma::write_fixed(
        t, {.soff = 1, .attr = dma::kAttr8Bit, .nbytes = 1, .csr = dma::kCsrIntmajor | dma::kCsrDreq});
    r8(dmamux::chcfg(kUart0TxDmaChannel)) = 0;
    r8(dmamux::chcfg(kUart0TxDmaChannel)) =
        static_cast<std::uint8_t>(dmamux::kChcfgEnbl | dmamux::kSourceUart0Tx);
    enable_irq(dma::irq_channel(kUart0TxDmaChannel), 2);
    r8(kUart + uart::kC5) = uart::kC5Tdmas;             // TDRE requests DMA transfers, not interrupts
    c2 = static_cast<std::uint8_t>(c2 | uart::kC2Tie);  // on for good: the DMA channel's ERQ gates it
  }
  enable_irq(irq::kUart0RxTx, 2);
  r8(kUart + uart::kC2) = c2;
  running_ = true;
}

namespace {
/// The TX DMA channel as UartTxDmaPump starts it.
struct Uart0TxDma {
  void start(const std::uint8_t* from, std::size_t n) const {
    const std::uintptr_t t = dma::tcd(kUart0TxDmaChannel);
    r8(dma::kCdne) = static_cast<std::uint8_t>(kUart0TxDmaChannel);  // the last run's DONE
    r32(t + dma::kTcdSaddr) = reinterpret_cast<std::uintptr_t>(from);
    r16(t + dma::kTcdCiter) = static_cast<std::uint16_t>(n);  // ELINK 0: 15-bit count (n <= kMaxRun)
    r16(t + dma::kTcdBiter) = static_cast<std::uint16_t>(n);
    r8(dma::kSerq) = static_cast<std::uint8_t>(kUart0TxDmaChannel);  // TDRE's requests now move bytes
  }
};
}  // namespace

void Uart0Serial::on_tx_dma_complete() {
  r8(dma::kCint) = static_cast<std::uint8_t>(kUart0TxDmaChannel);
  Uart0TxDma dma_channel;
  tx_pump_.complete(tx_, dma_channel);
  tx_dma_transfers_ = tx_dma_transfers_ + 1u;
}

std::size_t Uart0Serial::write(std::span<const std::uint8_t> bytes) {
  const std::size_t n = tx_.push(bytes);
  if (n > 0) start_tx();
  return n;
}

void Uart0Serial::start_tx() {
  // The completion interrupt (kDma) and the status interrupt (kInterrupt) also start transmissions, so
  // this runs with interrupts masked.
  if (!running_) return;  // start() left the UART off (or has not run): nothing would move the bytes
  const InterruptLock lock;
  if (tx_mode_ == Uart0Tx::kDma) {
    Uart0TxDma dma_channel;
    tx_pump_.kick(tx_, dma_channel);  // nothing when a run is in flight: its completion starts the next
  } else {
    // TIE on: the handler drains the ring and turns it off when empty.
    r8(kUart + uart::kC2) = static_cast<std::uint8_t>(r8(kUart + uart::kC2) | uart::kC2Tie);
  }
}

std::size_t Uart0Serial::read(std::span<std::uint8_t> out) {
  return rx_.pop(out);
}

UartCounters Uart0Serial::counters() const {
  return {rx_ring_overflows_,    overruns_,   framing_errors_,
          rx_underflow_flushes_, interrupts_, tx_dma_transfers_};
}

namespace {
/// UART0's registers as uart_fifo_service() reads and writes them.
struct Uart0Registers {
  std::uint8_t s1() const { return r8(kUart + uart::kS1); }
  std::uint8_t c2() const { return r8(kUart + uart::kC2); }
  std::uint8_t rcfifo() const { return r8(kUart + uart::kRcfifo); }
  std::uint8_t tcfifo() const { return r8(kUart + uart::kTcfifo); }
  std::uint8_t sfifo() const { return r8(kUart + uart::kSfifo); }
  std::uint8_t read_d() const { return r8(kUart + uart::kD); }
  void write_d(std::uint8_t b) const { r8(kUart + uart::kD) = b; }
  void set_c2(std::uint8_t v) const { r8(kUart + uart::kC2) = v; }
  void flush_rx() const { r8(kUart + uart::kCfifo) = uart::kCfifoRxflush; }  // the enables are all 0
  void clear_sfifo(std::uint8_t w1c) const { r8(kUart + uart::kSfifo) = w1c; }
};
}  // namespace

void Uart0Serial::on_interrupt() {
  Uart0Registers registers;
  UartServiceEvents e;
  if (tx_mode_ == Uart0Tx::kDma) {
    uart_fifo_receive(registers, rx_, registers.s1(), e);  // TDRE goes to the DMA, not here
  } else {
    e = uart_fifo_service(registers, rx_, tx_, tx_depth_);
  }
  interrupts_ = interrupts_ + 1u;
  // The rare events only cost a store when they happen.
  if ((e.rx_ring_overflows | e.overruns | e.framing_errors | e.rx_underflow_flushes) != 0) {
    rx_ring_overflows_ = rx_ring_overflows_ + e.rx_ring_overflows;
    overruns_ = overruns_ + e.overruns;
    framing_errors_ = framing_errors_ + e.framing_errors;
    rx_underflow_flushes_ = rx_underflow_flushes_ + e.rx_underflow_flushes;
  }
}

}  // namespace ts::firmware::k64f

extern "C" void UART0_RX_TX_IRQHandler() {
  if (ts::firmware::k64f::g_uart0 != nullptr) ts::firmware::k64f::g_uart0->on_interrupt();
}

extern "C" void DMA8_IRQHandler() {
  if (ts::firmware::k64f::g_uart0 != nullptr) ts::firmware::k64f::g_uart0->on_tx_dma_complete();
}
