#include "trackstation/firmware/k64f/nrf24_radio.hpp"

#include "trackstation/firmware/k64f/registers.hpp"
#include "trackstation/firmware/k64f/system.hpp"

namespace ts::firmware::k64f {
namespace {

Nrf24Radio* g_radio = nullptr;

constexpr std::uint8_t kIrqPriority = 3;

}  // namespace

void Nrf24Radio::transfer_blocking(const SpiBatch& batch) {
  spi_.transfer_blocking(batch.out, batch.in, batch.frames);
}

bool Nrf24Radio::start() {
  g_radio = this;
  pins_.ce.make_output(false);
  pins_.irq.make_input_pullup();
  spi_.start();
  delay_us(100'000);  // power-on reset (Product Specification: 100 ms)

  transfer_blocking(seq_.configuration_batch());
  transfer_blocking(seq_.read_back_batch());
  if (!seq_.read_back_ok()) {
    seq_.started();  // refuses every send()
    return false;
  }
  transfer_blocking(seq_.enter_rx_batch());
  delay_us(5'000);  // power down -> standby (1.5 ms with a crystal; margin)
  pins_.ce.set();   // receive mode
  seq_.started();
  // A detached batch's end: CE high, then the IRQ pin's interrupt armed (arm_pin(true)'s PCR value).
  spi_.set_detached_end(pins_.ce.gpio + reg::gpio::kPsor, pins_.ce.mask(),
                        reg::port::pcr(pins_.irq.port, pins_.irq.pin), armed_pcr());
  enable_irq(spi_.completion_irq(), kIrqPriority);
  arm_pin(true);
  enable_irq(reg::irq::kPortC, kIrqPriority);
  return true;
}

// Flattened (the sequencer's send/receive and the pend inline: no second call, no spilled span or flag);
// docs/performance.md prices these too.
[[gnu::flatten]] bool Nrf24Radio::send(std::span<const std::uint8_t> payload) {
  bool wake = false;
  const bool queued = seq_.send(payload, wake);
  if (wake) pend_service();
  return queued;
}

[[gnu::flatten]] std::size_t Nrf24Radio::receive(std::span<std::uint8_t, hal::kRadioMaxPayload> out) {
  return seq_.receive(out);
}

hal::RadioCounters Nrf24Radio::counters() const {
  // The last transmission's counts are added once its detached batch back to PRX is over (a few us after
  // TX_DS), here or at the radio's next interrupt: masked, so the two do not both add them.
  const InterruptLock lock;
  if (spi_.detached_over()) seq_.settle_counts();
  return seq_.counters();
}

void Nrf24Radio::pend_service() {
  // pend_irq(reg::irq::kPortC), inline: one store of a constant to a constant address.
  reg::r32(reg::scs::nvic_ispr(reg::irq::kPortC)) = reg::scs::nvic_bit(reg::irq::kPortC);
}

std::uint32_t Nrf24Radio::armed_pcr() {
  return reg::port::pcr_mux(1) | reg::port::kPcrPe | reg::port::kPcrPs | reg::port::kPcrIsf |
         reg::port::kPcrIrqcLogicZero;
}

void Nrf24Radio::arm_pin(bool armed) const {
  // The pin's PCR with ISF written 1 (cleared): with IRQC = 0 the level interrupt is off while batches
  // run; armed again (IRQC = logic zero) while the pin is still low, the flag sets and the handler
  // runs again at once.
  reg::r32(reg::port::pcr(pins_.irq.port, pins_.irq.pin)) =
      armed ? armed_pcr() : armed_pcr() & ~reg::port::kPcrIrqcLogicZero;
}

void Nrf24Radio::apply(Nrf24Sequencer::Step step) {
  if (step.ce() == Nrf24Sequencer::Ce::kLow) pins_.ce.clear();
  if (step.ce() == Nrf24Sequencer::Ce::kHigh) pins_.ce.set();
  switch (step.action()) {
    case Nrf24Sequencer::Action::kRun: {
      batch_running_ = true;
      const SpiBatch& batch = seq_.batch();
      spi_.begin(batch.out, batch.in, batch.frames);
      break;
    }
    case Nrf24Sequencer::Action::kRunDetached: {
      // No completion interrupt: the DMA raises CE and arms the pin when the batch is over.
      const SpiBatch& batch = seq_.batch();
      spi_.begin(batch.out, batch.in, batch.frames, true);
      break;
    }
    case Nrf24Sequencer::Action::kIdle:
      arm_pin(true);
      break;
    case Nrf24Sequencer::Action::kBusy:
      break;  // the running batch's completion looks at everything again
  }
}

// Flattened (apply, the SPI start and the clock inline): docs/performance.md prices these paths.
[[gnu::flatten]] void Nrf24Radio::on_pin_interrupt() {
  // A detached batch (to PTX, or back to PRX) may still run when send() pends this: the sequencer's next
  // batch, and its answer, wait for its end (microseconds; its end arms the pin, so the disarm comes after).
  spi_.wait_detached_end();
  arm_pin(false);
  apply(seq_.service(!pins_.irq.read(), clock_.now_ms()));
}

[[gnu::flatten]] void Nrf24Radio::on_batch_interrupt() {
  spi_.acknowledge();
  if (!batch_running_) return;  // the start-up batches' request, left pending in the NVIC
  batch_running_ = false;
  apply(seq_.batch_done(clock_.now_ms()));
}

}  // namespace ts::firmware::k64f

extern "C" void PORTC_IRQHandler() {
  if (ts::firmware::k64f::g_radio != nullptr) ts::firmware::k64f::g_radio->on_pin_interrupt();
}

extern "C" void DMA0_IRQHandler() {
  if (ts::firmware::k64f::g_radio != nullptr) ts::firmware::k64f::g_radio->on_batch_interrupt();
}
