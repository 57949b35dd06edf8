#include "trackstation/firmware/k64f/spi.hpp"

#include "trackstation/firmware/k64f/nrf24_sequencer.hpp"
#include "trackstation/firmware/k64f/registers.hpp"

namespace ts::firmware::k64f {

using namespace reg;

// The sequencer builds its frames in the PUSHR layout this engine writes unchanged.
static_assert(spi_frame::kKeepSelected == spi_dma::kPushrCont && spi_frame::kSelect == spi_dma::kPushrPcs0);

void Spi::start() {
  r32(sim::kScgc6) |= clock_gate_ | dma::kSimScgc6Dmamux;
  r32(dma::kSimScgc7) |= dma::kSimScgc7Dma;

  // Halted while configuring, FIFOs cleared, PCS0 inactive high.
  r32(base_ + spi::kMcr) =
      spi::kMcrMstr | spi_dma::kMcrPcsisPcs0 | spi::kMcrClrTxf | spi::kMcrClrRxf | spi::kMcrHalt;
  r32(base_ + spi::kCtar0) = spi::ctar_fmsz(8) | spi::ctar_pbr(1) | spi::ctar_br(0) | spi_dma::ctar_cssck(0) |
                             spi_dma::ctar_asc(0) | spi_dma::ctar_dt(1);
  r32(base_ + spi::kSr) =
      spi::kSrTcf | spi::kSrEoqf | spi::kSrTfuf | spi::kSrTfff | spi::kSrRfof | spi::kSrRfdf;
  r32(base_ + spi_dma::kRser) = spi_dma::kRserRfdfRe | spi_dma::kRserRfdfDirs;

  // Receive channel: POPR -> memory, 4 bytes per request, the destination set per batch.
  const std::uintptr_t rx = dma::tcd(dma_.rx_channel);
  r32(rx + dma::kTcdSaddr) = base_ + spi::kPopr;
  dma::write_fixed(rx, {.doff = 4, .csr = dma::kCsrIntmajor | dma::kCsrDreq});
  // Transmit channel: memory -> PUSHR, started only by the receive channel's link (no DMAMUX source).
  const std::uintptr_t tx = dma::tcd(dma_.tx_channel);
  r32(tx + dma::kTcdDaddr) = base_ + spi::kPushr;
  dma::write_fixed(tx, {.soff = 4});

  r8(dmamux::chcfg(dma_.rx_channel)) = 0;
  r8(dmamux::chcfg(dma_.tx_channel)) = 0;
  r8(dmamux::chcfg(dma_.rx_channel)) = static_cast<std::uint8_t>(dmamux::kChcfgEnbl | dma_.request_source);

  r32(base_ + spi::kMcr) = spi::kMcrMstr | spi_dma::kMcrPcsisPcs0;  // HALT = 0: running
}

void Spi::set_detached_end(std::uintptr_t address0, std::uint32_t value0, std::uintptr_t address1,
                           std::uint32_t value1) {
  end_values_[0] = value0;
  end_values_[1] = value1;
  const std::uintptr_t addresses[2] = {address0, address1};
  for (unsigned i = 0; i < 2; ++i) {
    // One 32-bit transfer, started by a link; SADDR/DADDR do not move (offsets 0), CITER reloads from BITER
    // at the end, so the TCD serves every detached batch unchanged. The first links on to the second.
    const unsigned channel = dma_.end_channels[i];
    const std::uintptr_t t = dma::tcd(channel);
    r8(dmamux::chcfg(channel)) = 0;  // no request source: started by links only
    r32(t + dma::kTcdSaddr) = reinterpret_cast<std::uintptr_t>(&end_values_[i]);
    r32(t + dma::kTcdDaddr) = addresses[i];
    r16(t + dma::kTcdCiter) = 1;
    r16(t + dma::kTcdBiter) = 1;
    dma::write_fixed(t, {.csr = i == 0 ? static_cast<std::uint16_t>(
                                             dma::kCsrMajorelink | dma::csr_majorlinkch(dma_.end_channels[1]))
                                       : std::uint16_t{0}});
  }
}

void Spi::transfer_blocking(const std::uint32_t* out, std::uint32_t* in, std::size_t frames) {
  begin(out, in, frames);
  while ((r16(dma::tcd(dma_.rx_channel) + dma::kTcdCsr) & dma::kCsrDone) == 0) {
  }
  acknowledge();
}

unsigned Spi::completion_irq() const {
  return dma::irq_channel(dma_.rx_channel);
}

}  // namespace ts::firmware::k64f
