#pragma once
// hal::SerialPort on UART0, PTB16 = UART0_RX and PTB17 = UART0_TX (ALT3): the OpenSDA debug
// interface's virtual COM port on the FRDM-K64F (the bridge's USB serial line to the station).
// 8N1 at the given rate from the 120 MHz core clock: SBR = clock / (16 baud), BRFA = the remaining
// 1/32 steps (115 200 baud: SBR 65, BRFA 3, 115 218 baud, 0.02 % fast).
//
// With the UART's FIFOs on (8 datawords each way on UART0, read from PFIFO at start-up). TX by eDMA on
// channel kUart0TxDmaChannel (8; channels 0..3 are the radio's): TDRE, once one byte is left in the TX
// FIFO, requests a one-byte DMA transfer from the TX ring, which the DMA reads in place, one transfer and
// one completion interrupt per contiguous run of the ring (about one per frame). RX: the status interrupt
// when 6 bytes wait (RWFIFO), and the idle-line interrupt (S1 IDLE, C2 ILIE) for the tail of a burst below
// that. Uart0Tx::kInterrupt instead refills the TX FIFO from the status interrupt (7 bytes an interrupt),
// for an image that needs channel 8. The bookkeeping is uart_fifo.hpp's, host-tested.
//
// Context: write/read/writable from the main loop; the UART0 status interrupt moves received bytes from
// the RX FIFO into the RX ring, the DMA channel's completion interrupt advances the TX ring and starts
// the next run. One instance per image (the handlers find it through a static pointer).

#include <cstddef>
#include <cstdint>
#include <span>

#include "trackstation/firmware/hal/byte_ring.hpp"
#include "trackstation/firmware/hal/serial_port.hpp"
#include "trackstation/firmware/k64f/uart_fifo.hpp"

namespace ts::firmware::k64f {

/// UART0's own error counts (what the hardware flags).
struct UartCounters {
  std::uint32_t rx_ring_overflows = 0;     ///< bytes received while the RX ring was full (lost)
  std::uint32_t overruns = 0;              ///< OR seen: a byte arrived with the RX FIFO full (>= 1 lost each)
  std::uint32_t framing_errors = 0;        ///< FE seen: a byte with a 0 stop bit (kept: the CRC checks)
  std::uint32_t rx_underflow_flushes = 0;  ///< IDLE/OR/FE cleared from an empty RX FIFO: RXUF, FIFO flushed
  std::uint32_t interrupts = 0;            ///< UART0 status interrupts served (RX, idle; TX with kInterrupt)
  std::uint32_t tx_dma_transfers = 0;      ///< TX DMA runs completed (kDma: one completion interrupt each)
};

/// The eDMA channel of UART0's transmitter (its completion interrupt is IRQ 8, DMA8_IRQHandler).
inline constexpr unsigned kUart0TxDmaChannel = 8;

/// How UART0's transmitter is fed.
enum class Uart0Tx : std::uint8_t {
  kDma,        ///< eDMA channel kUart0TxDmaChannel, one interrupt per run of the TX ring
  kInterrupt,  ///< the status interrupt refills the TX FIFO (one interrupt per 7 bytes)
};

class Uart0Serial final : public hal::SerialPort {
 public:
  explicit Uart0Serial(std::uint32_t baud, Uart0Tx tx = Uart0Tx::kDma) : baud_(baud), tx_mode_(tx) {}
  Uart0Serial(const Uart0Serial&) = delete;
  Uart0Serial& operator=(const Uart0Serial&) = delete;

  /// Pins, clock gates, baud rate, the FIFOs and their watermarks, the TX DMA channel (kDma), receiver
  /// and transmitter on, the status interrupt and the DMA completion interrupt (priority 2).
  void start();

  std::size_t writable() const override { return tx_.free(); }
  std::size_t write(std::span<const std::uint8_t> bytes) override;
  std::size_t read(std::span<std::uint8_t> out) override;
  UartCounters counters() const;

  /// UART0 status interrupt: RDRF/IDLE -> the RX FIFO's bytes into the RX ring; with kInterrupt also
  /// TDRE -> the TX FIFO filled from the TX ring (uart_fifo_service).
  void on_interrupt();
  /// The TX DMA channel's major loop done: the run leaves the TX ring, the next one starts.
  void on_tx_dma_complete();

 private:
  /// After bytes were queued: the DMA run started (kDma) or TIE turned on (kInterrupt). Out of line, so
  /// that the cycle budget prices it apart from the ring's push (scripts/k64f_uart0_paths.py).
  [[gnu::noinline]] void start_tx();

  std::uint32_t baud_;
  Uart0Tx tx_mode_;
  bool running_ = false;  // start() configured the UART (a rate it can make)
  hal::ByteRing<1024> rx_;
  hal::ByteRing<2048> tx_;
  UartTxDmaPump tx_pump_;
  std::uint32_t tx_depth_ = 1;  // TX FIFO depth in datawords (PFIFO), set by start()
  volatile std::uint32_t rx_ring_overflows_ = 0;
  volatile std::uint32_t overruns_ = 0;
  volatile std::uint32_t framing_errors_ = 0;
  volatile std::uint32_t rx_underflow_flushes_ = 0;
  volatile std::uint32_t interrupts_ = 0;
  volatile std::uint32_t tx_dma_transfers_ = 0;
};

}  // namespace ts::firmware::k64f
