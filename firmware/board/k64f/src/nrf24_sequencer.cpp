#include "trackstation/firmware/k64f/nrf24_sequencer.hpp"

#include <algorithm>

namespace ts::firmware::k64f {
namespace {

using spi_frame::byte_of;
using spi_frame::last;
using spi_frame::more;

/// Counters with one writer at a time (the interrupt handlers, or counters() with them masked): a plain
/// load and store, no read-modify-write loop.
void add(std::atomic<std::uint32_t>& counter, std::uint32_t n) {
  counter.store(counter.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
}

/// Appends nRF24 commands to a frame buffer.
class Frames {
 public:
  explicit Frames(std::uint32_t* out) : out_(out) {}
  void command(std::uint8_t c) { out_[n_++] = last(c); }
  void write(std::uint8_t reg, std::uint8_t value) {
    out_[n_++] = more(static_cast<std::uint8_t>(nrf24::kCmdWriteRegister | reg));
    out_[n_++] = last(value);
  }
  void write(std::uint8_t reg, std::span<const std::uint8_t> bytes) {
    out_[n_++] = more(static_cast<std::uint8_t>(nrf24::kCmdWriteRegister | reg));
    for (std::size_t i = 0; i + 1 < bytes.size(); ++i) out_[n_++] = more(bytes[i]);
    out_[n_++] = last(bytes.back());
  }
  /// A command with one answer byte (a register read, R_RX_PL_WID).
  void read1(std::uint8_t c) {
    out_[n_++] = more(c);
    out_[n_++] = last(nrf24::kCmdNop);
  }
  void tail() { read1(nrf24::kCmdReadRxPayloadWidth); }
  std::size_t size() const { return n_; }

 private:
  std::uint32_t* out_;
  std::size_t n_ = 0;
};

/// Appends the frames of R_RX_PL_WID, the last command of every runtime batch.
void put_tail(std::uint32_t* at) {
  at[0] = more(nrf24::kCmdReadRxPayloadWidth);
  at[1] = last(nrf24::kCmdNop);
}

}  // namespace

Nrf24Sequencer::Nrf24Sequencer(const Nrf24Config& config) : config_(config) {
  read_out_[0] = more(nrf24::kCmdReadRxPayload);
  for (std::size_t i = 1; i < read_out_.size(); ++i) read_out_[i] = more(nrf24::kCmdNop);
  // The TX slots' W_TX_PAYLOAD frame, and their payload frames as put_payload_frames() expects them.
  for (TxSlot& slot : tx_.slots) {
    slot.frames[kTxPayloadAt] = more(nrf24::kCmdWriteTxPayload);
    for (std::size_t i = 0; i < hal::kRadioMaxPayload; ++i) slot.frames[kTxPayloadAt + 1 + i] = more(0);
  }
}

SpiBatch Nrf24Sequencer::configuration_batch() {
  Frames f(misc_out_.data());
  const auto address = [](std::uint8_t link_address) {
    // Address registers are written least significant byte first; that byte goes on air first.
    return std::array<std::uint8_t, nrf24::kAddressBytes>{link_address, kAddressBase[0], kAddressBase[1],
                                                          kAddressBase[2], kAddressBase[3]};
  };
  f.write(nrf24::kRegConfig, static_cast<std::uint8_t>(nrf24::kConfigBase & ~nrf24::kConfigPwrUp));
  f.write(nrf24::kRegEnAa, nrf24::kPipes01);
  f.write(nrf24::kRegEnRxAddr, nrf24::kPipes01);
  f.write(nrf24::kRegSetupAw, nrf24::kSetupAw5Bytes);
  f.write(nrf24::kRegSetupRetr, static_cast<std::uint8_t>(((config_.retransmit_delay_code & 0xFu) << 4) |
                                                          (config_.retransmit_count & 0xFu)));
  f.write(nrf24::kRegRfCh, static_cast<std::uint8_t>(config_.channel & 0x7Fu));
  f.write(nrf24::kRegRfSetup, nrf24::kRfSetup2MbpsZeroDbm);
  f.write(nrf24::kRegFeature, nrf24::kFeatureEnDpl);
  f.write(nrf24::kRegDynpd, nrf24::kPipes01);
  f.write(nrf24::kRegRxAddrP1, address(config_.own_link_address));
  f.write(nrf24::kRegRxAddrP0, address(config_.peer_link_address));
  f.write(nrf24::kRegTxAddr, address(config_.peer_link_address));
  f.command(nrf24::kCmdFlushTx);
  f.command(nrf24::kCmdFlushRx);
  f.write(nrf24::kRegStatus, nrf24::kStatusRxDr | nrf24::kStatusTxDs | nrf24::kStatusMaxRt);
  return {misc_out_.data(), misc_in_.data(), f.size()};
}

SpiBatch Nrf24Sequencer::read_back_batch() {
  Frames f(misc_out_.data());
  f.read1(nrf24::kCmdReadRegister | nrf24::kRegRfCh);
  f.read1(nrf24::kCmdReadRegister | nrf24::kRegSetupAw);
  f.read1(nrf24::kCmdReadRegister | nrf24::kRegFeature);
  return {misc_out_.data(), misc_in_.data(), f.size()};
}

bool Nrf24Sequencer::read_back_ok() {
  ok_ = byte_of(misc_in_[1]) == (config_.channel & 0x7Fu) && byte_of(misc_in_[3]) == nrf24::kSetupAw5Bytes &&
        byte_of(misc_in_[5]) == nrf24::kFeatureEnDpl;
  return ok_;
}

SpiBatch Nrf24Sequencer::enter_rx_batch() {
  Frames f(misc_out_.data());
  f.write(nrf24::kRegConfig, nrf24::kConfigRx);
  return {misc_out_.data(), misc_in_.data(), f.size()};
}

void Nrf24Sequencer::started() {
  running_.store(ok_, std::memory_order_relaxed);
  mode_ = ok_ ? Mode::kRx : Mode::kStandby;
}

hal::RadioCounters Nrf24Sequencer::counters() const {
  return {sent_.load(std::memory_order_relaxed), retries_.load(std::memory_order_relaxed),
          losses_.load(std::memory_order_relaxed), dropped_.load(std::memory_order_relaxed)};
}

bool Nrf24Sequencer::timed_out(std::uint32_t now_ms) const {
  return timeout_due(now_ms);
}

Nrf24Sequencer::Step Nrf24Sequencer::service(bool irq_asserted, std::uint32_t now_ms) {
  if (mode_ == Mode::kStandby) return {Action::kIdle, Ce::kKeep};
  if (busy_) return {Action::kBusy, Ce::kKeep};
  if (back_to_rx_) return after_back_to_rx(irq_asserted, now_ms);
  if (mode_ == Mode::kTx) {
    // A detached batch switched to PTX (the only way into it) and is over by now: its slot is free. Every
    // later batch starts from here or from a batch_done() after here, so only this entry settles it.
    settle_tx_pop();
    // In PTX only TX_DS and MAX_RT reach the pin (RX_DR is masked): the transmission is over.
    const bool timeout = !irq_asserted && timed_out(now_ms);
    if (irq_asserted || timeout) return finish_tx(timeout, now_ms, Ce::kKeep);
    return {Action::kIdle, Ce::kKeep};
  }
  if (irq_asserted) return probe(Ce::kKeep);
  // The pin is high and every batch looked at STATUS before the sequencer went idle: no flag is set and
  // the RX FIFO is empty.
  return decide(nrf24::kStatusRxPnoEmpty, 0, now_ms, Ce::kKeep);
}

Nrf24Sequencer::Step Nrf24Sequencer::after_back_to_rx(bool irq_asserted, std::uint32_t now_ms) {
  // The detached batch back to PRX is over (Nrf24Radio waits for a detached batch's end before it calls
  // service()): its counts, then the STATUS and width of its R_RX_PL_WID decide, as batch_done() would
  // have. With the pin low a probe looks again instead (a flag is set now: RX_DR, the only one in PRX).
  back_to_rx_ = false;
  settle_counts();
  if (irq_asserted) return probe(Ce::kKeep);
  return decide(byte_of(misc_in_[kBackToRxFrames - 2]), byte_of(misc_in_[kBackToRxFrames - 1]), now_ms,
                Ce::kKeep);
}

Nrf24Sequencer::Step Nrf24Sequencer::batch_done(std::uint32_t now_ms) {
  busy_ = false;
  Ce ce = ce_high_after_ ? Ce::kHigh : Ce::kKeep;
  ce_high_after_ = false;
  switch (flight_) {
    case Flight::kRead: {
      RxSlot& slot = *read_slot_;
      slot.size = read_width_;
      if (&slot == &rx_scratch_) {
        add(rx_overflows_, 1);
      } else {
        rx_.commit_push();
      }
      // Back to the prefilled NOPs where this read put its suffix (five stores, no loop).
      static_assert(kRxSuffix + 1 == 5);
      std::uint32_t* f = read_out_.data() + read_width_;
      constexpr std::uint32_t kNop = more(nrf24::kCmdNop);
      f[0] = kNop;
      f[1] = kNop;
      f[2] = kNop;
      f[3] = kNop;
      f[4] = kNop;
      break;
    }
    case Flight::kFinishTx:
      count_finish(in_);
      break;
    case Flight::kOther:
    case Flight::kNone:
      break;
  }
  if (pop_tx_after_) {
    pop_tx_after_ = false;
    tx_.commit_pop();  // its frames have been sent: the slot is free for send()
  }
  flight_ = Flight::kNone;
  return decide(byte_of(in_[frames_ - 2]), byte_of(in_[frames_ - 1]), now_ms, ce);
}

void Nrf24Sequencer::count_finish(const std::uint32_t* in) const {
  // R OBSERVE_TX's answer: STATUS (TX_DS or MAX_RT; neither after a timeout), ARC_CNT.
  const std::uint8_t status = byte_of(in[0]);
  const std::uint8_t arc = byte_of(in[1]) & 0x0Fu;
  if ((status & nrf24::kStatusTxDs) != 0) {
    add(retries_, arc);
  } else if ((status & nrf24::kStatusMaxRt) != 0) {
    add(retries_, arc);
    add(losses_, 1);
  } else {
    add(losses_, 1);  // timed out: FLUSH_TX dropped it
  }
}

void Nrf24Sequencer::settle_counts() const {
  if (!counts_pending_) return;
  counts_pending_ = false;
  count_finish(misc_in_.data());
}

Nrf24Sequencer::Step Nrf24Sequencer::decide(std::uint8_t status, std::uint8_t width, std::uint32_t now_ms,
                                            Ce ce) {
  if (mode_ == Mode::kTx) {
    if ((status & (nrf24::kStatusTxDs | nrf24::kStatusMaxRt)) != 0) return finish_tx(false, now_ms, ce);
    if (timed_out(now_ms)) return finish_tx(true, now_ms, ce);
  }
  if ((status & nrf24::kStatusRxPnoMask) != nrf24::kStatusRxPnoEmpty) {
    if (width >= 1 && width <= hal::kRadioMaxPayload) return read_payload(width, ce);
    return flush_rx(ce);  // a corrupt width: the specification says flush
  }
  const std::uint8_t stale = static_cast<std::uint8_t>(
      status & (mode_ == Mode::kRx ? nrf24::kStatusRxDr | nrf24::kStatusTxDs | nrf24::kStatusMaxRt
                                   : nrf24::kStatusRxDr));
  if (stale != 0) return clear_flags(stale, ce);
  if (mode_ == Mode::kRx && !tx_.empty()) return start_tx(now_ms);
  return {Action::kIdle, ce};
}

Nrf24Sequencer::Step Nrf24Sequencer::run(Flight flight, Ce ce, const std::uint32_t* out, std::uint32_t* in,
                                         std::size_t frames) {
  busy_ = true;
  flight_ = flight;
  in_ = in;
  frames_ = frames;
  batch_ = {out, in, frames};
  return {Action::kRun, ce};
}

Nrf24Sequencer::Step Nrf24Sequencer::probe(Ce ce) {
  put_tail(misc_out_.data());
  return run(Flight::kOther, ce, misc_out_.data(), misc_in_.data(), kTailFrames);
}

Nrf24Sequencer::Step Nrf24Sequencer::read_payload(std::uint8_t width, Ce ce) {
  // R_RX_PAYLOAD (the command and width NOPs, prefilled: only the last NOP ends the command), W STATUS
  // (RX_DR), R_RX_PL_WID; the answer lands in an RX slot, payload at frames 1..width.
  std::uint32_t* f = read_out_.data() + width;
  f[0] = last(nrf24::kCmdNop);
  f[1] = more(nrf24::kCmdWriteRegister | nrf24::kRegStatus);
  f[2] = last(nrf24::kStatusRxDr);
  put_tail(f + 3);
  read_width_ = width;
  read_slot_ = rx_.full() ? &rx_scratch_ : &rx_.back();
  return run(Flight::kRead, ce, read_out_.data(), read_slot_->frames.data(), width + 1u + kRxSuffix);
}

Nrf24Sequencer::Step Nrf24Sequencer::flush_rx(Ce ce) {
  if (answered_by_recovery()) return chip_lost();
  Frames f(misc_out_.data());
  f.command(nrf24::kCmdFlushRx);
  f.write(nrf24::kRegStatus, nrf24::kStatusRxDr);
  f.tail();
  return run(Flight::kOther, ce, misc_out_.data(), misc_in_.data() + kRecoveryIn, f.size());
}

Nrf24Sequencer::Step Nrf24Sequencer::clear_flags(std::uint8_t flags, Ce ce) {
  if (answered_by_recovery()) return chip_lost();
  Frames f(misc_out_.data());
  f.write(nrf24::kRegStatus, flags);
  f.tail();
  return run(Flight::kOther, ce, misc_out_.data(), misc_in_.data() + kRecoveryIn, f.size());
}

bool Nrf24Sequencer::answered_by_recovery() const {
  // batch_ is the batch whose answer is being decided (every batch sets it: run(), start_tx, the batch
  // back to PRX; a service() with the pin high decides without one and never asks for a recovery).
  return batch_.in == misc_in_.data() + kRecoveryIn;
}

Nrf24Sequencer::Step Nrf24Sequencer::chip_lost() {
  // A flag clear or an RX flush asked for by the answer of a flag clear or an RX flush: a chip that takes
  // commands cannot answer so (the clear leaves no flag of the mode's own set behind, the flush an empty
  // RX FIFO; a payload received in the microseconds between makes RX_DR with a non-empty FIFO, which is
  // a read). The answers are not the chip's: MISO stuck high (STATUS 0xFF, bit 7 reads 0 on a chip) or
  // low (0x00: "pipe 0, width 0"), the chip absent or without power. Without this stop the two batches
  // alternate for ever at the radio's interrupt priority. Stopped: CE low, the pin left disarmed (kBusy:
  // nothing runs again), nothing on air (poll() pends no timeout), every later send() refused.
  mode_ = Mode::kStandby;
  on_air_.store(false, std::memory_order_relaxed);
  running_.store(false, std::memory_order_relaxed);
  return {Action::kBusy, Ce::kLow};
}

Nrf24Sequencer::Step Nrf24Sequencer::start_tx(std::uint32_t now_ms) {
  // CE low (Standby-I), W CONFIG (PTX), W_TX_PAYLOAD (send() wrote it); CE high afterwards, raised by the
  // engine, which also arms the IRQ pin: detached, no batch_done(). Until CE is high nothing can need the
  // sequencer (the payload is not on air yet, send() does not wake it while a payload is on air, the
  // timeout is 10 ms away), and a packet that arrived just before CE went low stays in the RX FIFO with
  // RX_DR set, masked in PTX: the batch that switches back to PRX reads it (its R_RX_PL_WID).
  TxSlot& slot = tx_.front();
  std::uint32_t* f = slot.frames.data();
  f[kTxPayloadAt - 2] = more(nrf24::kCmdWriteRegister | nrf24::kRegConfig);
  f[kTxPayloadAt - 1] = last(nrf24::kConfigTx);
  mode_ = Mode::kTx;
  tx_started_ms_.store(now_ms, std::memory_order_relaxed);
  on_air_.store(true, std::memory_order_relaxed);
  tx_pop_pending_.store(true, std::memory_order_relaxed);
  batch_ = {f + kTxPayloadAt - 2, misc_in_.data(), 2u + 1u + slot.size};
  return {Action::kRunDetached, Ce::kLow};
}

Nrf24Sequencer::Step Nrf24Sequencer::finish_tx(bool timeout, std::uint32_t now_ms, Ce ce) {
  // R OBSERVE_TX (STATUS: TX_DS or MAX_RT; ARC_CNT), FLUSH_TX, W STATUS (TX_DS | MAX_RT), then the next
  // payload (CE stays high: the chip leaves Standby-II for it) or W CONFIG (PRX) with CE low before and
  // high after. After a timeout CE goes low first, so the next payload starts from Standby-I.
  const auto prefix = [](std::uint32_t* f) {
    f[0] = more(nrf24::kCmdReadRegister | nrf24::kRegObserveTx);
    f[1] = last(nrf24::kCmdNop);
    f[2] = last(nrf24::kCmdFlushTx);
    f[3] = more(nrf24::kCmdWriteRegister | nrf24::kRegStatus);
    f[4] = last(nrf24::kStatusTxDs | nrf24::kStatusMaxRt);
  };
  if (!tx_.empty()) {
    TxSlot& slot = tx_.front();
    std::uint32_t* f = slot.frames.data();
    prefix(f);
    put_tail(f + kTxPayloadAt + 1 + slot.size);
    tx_started_ms_.store(now_ms, std::memory_order_relaxed);
    pop_tx_after_ = true;
    if (timeout) {
      ce = Ce::kLow;
      ce_high_after_ = true;
    }
    return run(Flight::kFinishTx, ce, f, misc_in_.data(), kTxPrefix + 1u + slot.size + kTailFrames);
  }
  // Back to PRX: a detached batch (CE low before it; at its end the engine raises CE and arms the pin) and
  // no batch_done(): its answer (the counts, the R_RX_PL_WID) is taken at the next entry, service(), or by
  // settle_counts() from counters() once the batch is over. Nothing is lost by the wait: a payload received
  // meanwhile sets RX_DR (unmasked in PRX: the pin), one in the RX FIFO already is in the R_RX_PL_WID's
  // answer, which the next entry reads, and send() wakes the service (the engine lets it wait for the end).
  std::uint32_t* f = misc_out_.data();
  prefix(f);
  f[kTxPrefix] = more(nrf24::kCmdWriteRegister | nrf24::kRegConfig);
  f[kTxPrefix + 1] = last(nrf24::kConfigRx);
  put_tail(f + kTxPrefix + 2);
  static_assert(kBackToRxFrames == kTxPrefix + 2 + kTailFrames);
  batch_ = {f, misc_in_.data(), kBackToRxFrames};
  back_to_rx_ = true;
  counts_pending_ = true;
  // A send() after this store wakes the service; one before it was seen in tx_ above (the interrupt
  // handler does not interleave with the main loop).
  on_air_.store(false, std::memory_order_relaxed);
  mode_ = Mode::kRx;
  return {Action::kRunDetached, Ce::kLow};
}

}  // namespace ts::firmware::k64f
