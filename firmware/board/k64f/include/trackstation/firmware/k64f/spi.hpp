#pragma once
// DSPI master driven by the eDMA: a batch of 32-bit frames in the PUSHR layout (each frame carries its own
// chip select and CONT bit, so one batch holds several device commands with the chip select deasserted
// between them) goes out and the frames shifted in land in memory, with one interrupt when the batch is
// over. SPI mode 0 (CPOL = 0, CPHA = 0), 8-bit frames, MSB first, PCS0 idles high. SCK = bus 60 MHz / 3 (PBR)
// / 2 (BR) = 10 MHz (the nRF24L01+'s limit); tCSC = tASC = 2 bus clocks (33 ns), tDT = 4 (67 ns, the
// nRF24's CSN high time is at least 50 ns). Reference manual chapters "Serial Peripheral Interface (SPI)",
// "Enhanced Direct Memory Access (eDMA)", "Direct Memory Access Multiplexer (DMAMUX)".
//
// One frame is in flight at a time (SPI1's FIFOs are 1 entry deep): the receive channel, requested by RFDF
// through the DMAMUX, moves POPR to memory and at the end of each of its minor loops but the last starts the
// transmit channel (channel link), which writes the next frame to PUSHR; begin() writes the first frame
// itself. SPI1 has a single DMA request source for both directions, which is why the transmit side is linked
// rather than requested. The receive channel's major loop end raises its interrupt: the batch is over. A
// detached batch raises no interrupt: its major loop end starts the first of two more channels (major
// link), which writes one word to a register and starts the second, which writes another (the radio: CE
// high, then the IRQ pin's interrupt armed).
//
// Context: begin(), wait_detached_end() and acknowledge() from the one interrupt priority that owns the
// device (and start-up), detached_over() from there or with it masked; the buffers must stay untouched until
// the batch is over.

#include <cstddef>
#include <cstdint>

#include "trackstation/firmware/k64f/registers.hpp"

namespace ts::firmware::k64f {

class Spi {
 public:
  struct Dma {
    std::uint8_t request_source;  ///< the DSPI's DMAMUX source (reg::dmamux::kSourceSpi1)
    unsigned rx_channel;          ///< eDMA channel for POPR -> memory; its IRQ is the completion interrupt
    unsigned tx_channel;          ///< eDMA channel for memory -> PUSHR, started by the rx channel's link
    unsigned end_channels[2];     ///< the two channels a detached batch's end starts, one after the other
  };

  /// base: reg::spi::kSpi0..2; clock_gate: its SIM_SCGC6 bit.
  constexpr Spi(std::uintptr_t base, std::uint32_t clock_gate, Dma dma)
      : base_(base),
        clock_gate_(clock_gate),
        dma_(dma),
        rx_tcd_(reg::dma::tcd(dma.rx_channel)),
        tx_tcd_(reg::dma::tcd(dma.tx_channel)),
        link_to_tx_(
            static_cast<std::uint16_t>(reg::dma::kIterElink | reg::dma::iter_linkch(dma.tx_channel))) {}

  /// Clock gates (DSPI, DMAMUX, eDMA), master mode, CTAR0 as above, RFDF as a DMA request, the TCD fields
  /// that never change, the DMAMUX channel.
  void start();
  /// The writes at the end of a detached batch: value0 to address0, then value1 to address1 (32-bit).
  /// After start(), before the first detached batch.
  void set_detached_end(std::uintptr_t address0, std::uint32_t value0, std::uintptr_t address1,
                        std::uint32_t value1);
  /// Starts a batch of frames (1..511): out[i] goes to PUSHR, POPR of that frame to in[i]. detached: no
  /// interrupt at its end but the two set_detached_end() writes.
  void begin(const std::uint32_t* out, std::uint32_t* in, std::size_t frames, bool detached = false) {
    using namespace reg;
    const std::uintptr_t rx = rx_tcd_;  // the TCD addresses and the link bits are the constructor's
    const auto n = static_cast<std::uint16_t>(frames);
    if (detached) {
      // The end's second channel sets DONE when it has written: detached_over() looks at it.
      r8(dma::kCdne) = static_cast<std::uint8_t>(dma_.end_channels[1]);
      detached_running_ = true;
    }
    r8(dma::kCdne) = static_cast<std::uint8_t>(dma_.rx_channel);
    r32(rx + dma::kTcdDaddr) = reinterpret_cast<std::uintptr_t>(in);
    r16(rx + dma::kTcdCsr) = detached ? static_cast<std::uint16_t>(dma::kCsrDreq | dma::kCsrMajorelink |
                                                                   dma::csr_majorlinkch(dma_.end_channels[0]))
                                      : static_cast<std::uint16_t>(dma::kCsrIntmajor | dma::kCsrDreq);
    if (n > 1) {
      const std::uintptr_t tx = tx_tcd_;
      r8(dma::kCdne) = static_cast<std::uint8_t>(dma_.tx_channel);
      r32(tx + dma::kTcdSaddr) = reinterpret_cast<std::uintptr_t>(out + 1);
      r16(tx + dma::kTcdCiter) = static_cast<std::uint16_t>(n - 1);
      r16(tx + dma::kTcdBiter) = static_cast<std::uint16_t>(n - 1);
      const auto linked = static_cast<std::uint16_t>(link_to_tx_ | n);
      r16(rx + dma::kTcdCiter) = linked;
      r16(rx + dma::kTcdBiter) = linked;
    } else {
      r16(rx + dma::kTcdCiter) = n;
      r16(rx + dma::kTcdBiter) = n;
    }
    asm volatile("dmb" ::: "memory");  // the frames are in memory before the DMA reads them
    r8(dma::kSerq) = static_cast<std::uint8_t>(dma_.rx_channel);
    r32(base_ + spi::kPushr) = out[0];
  }
  /// Whether the last detached batch is over, its end's two writes done (true when none was started): the
  /// end's second channel has set its DONE (TCD CSR; cleared by begin()).
  bool detached_over() const {
    return !detached_running_ ||
           (reg::r16(reg::dma::tcd(dma_.end_channels[1]) + reg::dma::kTcdCsr) & reg::dma::kCsrDone) != 0;
  }
  /// Waits until the last detached batch is over (a few microseconds at most: its frames at 10 MHz), so a
  /// batch can start. From the device's interrupt priority.
  void wait_detached_end() {
    if (!detached_running_) return;
    while (!detached_over()) {
    }
    detached_running_ = false;
  }
  /// Clears the completion interrupt's request (in its handler).
  void acknowledge() { reg::r8(reg::dma::kCint) = static_cast<std::uint8_t>(dma_.rx_channel); }
  /// Start-up only: begin(), wait for the end of the batch, acknowledge().
  void transfer_blocking(const std::uint32_t* out, std::uint32_t* in, std::size_t frames);
  /// The eDMA interrupt that ends a batch.
  unsigned completion_irq() const;

 private:
  std::uintptr_t base_;
  std::uint32_t clock_gate_;
  Dma dma_;
  std::uint32_t end_values_[2] = {0, 0};  // the detached end's source words (read by the DMA)
  bool detached_running_ = false;         // a detached batch started and not yet seen over
  std::uintptr_t rx_tcd_;                 // dma::tcd(rx_channel)
  std::uintptr_t tx_tcd_;                 // dma::tcd(tx_channel)
  std::uint16_t link_to_tx_;              // CITER/BITER ELINK with LINKCH = tx_channel
};

}  // namespace ts::firmware::k64f
