#pragma once
// hal::Radio on a Nordic nRF24L01+ (nRF24L01+ Product Specification 1.0): Nrf24Sequencer's command
// sequencing (the chip's configuration, the PRX/PTX switching, the queues and counters; see its header)
// on the FRDM-K64F's hardware: the SPI batches through Spi (DSPI + eDMA, CSN as the DSPI's PCS0), CE and
// the IRQ pin as GPIOs. Both ends sit in receive mode (PRX) and switch to PTX for their queued payloads:
// dynamic payload length (1..32 bytes), auto-acknowledge, 2-byte CRC, ARC automatic retransmissions ARD
// apart, 2 Mbit/s, 0 dBm.
//
// Addresses (5 bytes): each node listens on pipe 1 at its own address and sends to the peer's, with
// pipe 0 at the peer's address for the acknowledgements. The address is kAddressBase with the link
// address (link::address) as the first byte on air.
//
// Context: send(), receive(), counters() and poll() from the main loop; the SPI batches are started from
// the PORTC interrupt (the IRQ pin, a level-low interrupt, or pended by send()/poll()) and from the eDMA
// completion interrupt of the batch before, both at priority 3, so they never preempt each other. While
// batches run the pin's interrupt is off; it is armed again when the sequencer goes idle (by the eDMA itself,
// with CE high, at the end of the detached batches that switch to PTX and back to PRX; the PORTC handler
// waits for such a batch's end before it starts another). One instance per image (the handlers
// find it through a static pointer); the SPI's receive DMA channel must be 0 (its handler is
// DMA0_IRQHandler).

#include <cstddef>
#include <cstdint>
#include <span>

#include "trackstation/firmware/hal/radio.hpp"
#include "trackstation/firmware/k64f/gpio_pin.hpp"
#include "trackstation/firmware/k64f/nrf24_sequencer.hpp"
#include "trackstation/firmware/k64f/pit_clock.hpp"
#include "trackstation/firmware/k64f/spi.hpp"

namespace ts::firmware::k64f {

/// The nRF24L01+ pins the driver drives as GPIOs: CE output, IRQ input (active low). CSN is the SPI's PCS0.
struct Nrf24Pins {
  GpioPin ce;
  GpioPin irq;
};

class Nrf24Radio final : public hal::Radio {
 public:
  static constexpr auto kAddressBase = Nrf24Sequencer::kAddressBase;

  /// clock: the PIT's (not any hal::Clock: its now_ms() inlines into the handlers).
  Nrf24Radio(Spi& spi, const Nrf24Pins& pins, const Nrf24Config& config, const PitClock& clock)
      : spi_(spi), pins_(pins), clock_(clock), seq_(config) {}
  Nrf24Radio(const Nrf24Radio&) = delete;
  Nrf24Radio& operator=(const Nrf24Radio&) = delete;

  /// Pins, SPI, the chip's configuration (after its 100 ms power-on reset), receive mode, the PORTC and
  /// eDMA interrupts (priority 3). False if the chip does not read back its configuration (absent or
  /// miswired); the radio then refuses every send().
  bool start();

  bool send(std::span<const std::uint8_t> payload) override;
  std::size_t receive(std::span<std::uint8_t, hal::kRadioMaxPayload> out) override;
  /// With the radio's interrupts masked for a moment: the last transmission's counts are added here if its
  /// batch back to PRX is over and no interrupt has yet.
  hal::RadioCounters counters() const override;
  /// Payloads received while the RX queue was full (lost on this side).
  std::uint32_t rx_overflows() const { return seq_.rx_overflows(); }

  /// From the main loop once per tick: pends the service when a transmission is overdue (and only then;
  /// the clock is not even read while nothing is on air).
  void poll() {
    if (seq_.transmitting() && seq_.timeout_due(clock_.now_ms())) pend_service();
  }
  /// PORTC interrupt (the IRQ pin, or pended).
  void on_pin_interrupt();
  /// The SPI batch is over (eDMA channel interrupt).
  void on_batch_interrupt();

 private:
  static void pend_service();
  void apply(Nrf24Sequencer::Step step);
  static std::uint32_t armed_pcr();
  void arm_pin(bool armed) const;
  void transfer_blocking(const SpiBatch& batch);

  Spi& spi_;
  Nrf24Pins pins_;
  const PitClock& clock_;
  Nrf24Sequencer seq_;
  bool batch_running_ = false;  // ISRs only
};

}  // namespace ts::firmware::k64f
