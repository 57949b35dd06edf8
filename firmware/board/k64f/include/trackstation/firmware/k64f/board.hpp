#pragma once
// The FRDM-K64F board as both images use it: the nRF24L01+ on the RF/Wi-Fi header J6 (SPI1, ALT7:
// J6[4] PTD4 CSN as SPI1_PCS0, J6[5] PTD5 SCK, J6[6] PTD6 MOSI, J6[7] PTD7 MISO; as GPIOs: J6[3] PTB20 CE,
// J6[8] PTC18 IRQ; pin labels from the FRDM-K64F schematic as NXP's board files name them; PTD4's ALT7 is
// SPI1_PCS0 in the K64 data sheet's signal multiplexing table), its SPI on eDMA channels 0 (receive,
// requested by SPI1 through DMAMUX channel 0), 1 (transmit, linked) and 2, 3 (a detached batch's end:
// CE high, the IRQ pin armed), and the
// main loop that runs an application's tick once per millisecond of the PIT clock.
//
// Context: main() only.

#include <cstdint>

#include "trackstation/firmware/k64f/gpio_pin.hpp"
#include "trackstation/firmware/k64f/nrf24_radio.hpp"
#include "trackstation/firmware/k64f/pit_clock.hpp"
#include "trackstation/firmware/k64f/registers.hpp"
#include "trackstation/firmware/k64f/spi.hpp"
#include "trackstation/firmware/k64f/system.hpp"

namespace ts::firmware::k64f {

inline constexpr Nrf24Pins kRadioPins{
    .ce = {reg::port::kPortB, reg::gpio::kGpioB, 20},
    .irq = {reg::port::kPortC, reg::gpio::kGpioC, 18},
};

/// The radio header's SPI instance. The receive channel is 0: Nrf24Radio's handler is DMA0_IRQHandler.
inline Spi make_radio_spi() {
  return Spi{reg::spi::kSpi1, reg::sim::kScgc6Spi1,
             Spi::Dma{.request_source = reg::dmamux::kSourceSpi1,
                      .rx_channel = 0,
                      .tx_channel = 1,
                      .end_channels = {2, 3}}};
}

/// Configures the SPI1 pins of header J6 (the radio driver configures CE/IRQ itself).
inline void route_radio_spi_pins() {
  reg::r32(reg::port::pcr(reg::port::kPortD, 4)) = reg::port::pcr_mux(7) | reg::port::kPcrDse;  // SPI1_PCS0
  reg::r32(reg::port::pcr(reg::port::kPortD, 5)) = reg::port::pcr_mux(7) | reg::port::kPcrDse;  // SPI1_SCK
  reg::r32(reg::port::pcr(reg::port::kPortD, 6)) = reg::port::pcr_mux(7) | reg::port::kPcrDse;  // SPI1_SOUT
  reg::r32(reg::port::pcr(reg::port::kPortD, 7)) = reg::port::pcr_mux(7);                       // SPI1_SIN
}

/// Runs tick(now_ms) once for every millisecond of clock, in order, sleeping in between; after a
/// tick that overran, the missed milliseconds are ticked at once (the applications expect each
/// millisecond). Never returns.
template <typename Tick>
[[noreturn]] void run_every_millisecond(const PitClock& clock, Tick tick) {
  std::uint32_t done_ms = clock.now_ms();
  for (;;) {
    wait_for_interrupt_unless([&] { return clock.now_ms() != done_ms; });
    while (done_ms != clock.now_ms()) {
      ++done_ms;
      tick(done_ms);
    }
  }
}

}  // namespace ts::firmware::k64f
