// The FRDM-K64F nRF24L01+ driver's sequencing (firmware/board/k64f/.../nrf24_sequencer.hpp) on the host,
// against a model of the chip written from the nRF24L01+ Product Specification 1.0: the register file,
// STATUS (RX_DR / TX_DS / MAX_RT, RX_P_NO, TX_FULL) and the IRQ pin with CONFIG's masks, the 3-deep RX and TX
// FIFOs, CE and the PTX/PRX modes (a transmission starts when the chip is in PTX with CE high, a payload in
// the TX FIFO and MAX_RT clear), and every SPI command the driver uses, delimited by CSN as the DSPI frames
// say (CONT). The model records what the specification does not allow (PRIM_RX changed with CE high, a
// payload read of the wrong length, a write to a full TX FIFO, a frame without the chip select) and every
// payload that goes on air. The "air" is the test: it ends transmissions (acknowledged or MAX_RT) and
// delivers received payloads.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "trackstation/firmware/k64f/nrf24_sequencer.hpp"

namespace ts::firmware::k64f {
namespace {

using Bytes = std::vector<std::uint8_t>;

class Nrf24Model {
 public:
  Nrf24Model() {
    // Reset values (Product Specification, register map) of the registers the tests look at.
    regs_[nrf24::kRegConfig] = 0x08;
    regs_[nrf24::kRegEnAa] = 0x3F;
    regs_[nrf24::kRegEnRxAddr] = 0x03;
    regs_[nrf24::kRegSetupAw] = 0x03;
    regs_[nrf24::kRegSetupRetr] = 0x03;
    regs_[nrf24::kRegRfCh] = 0x02;
    regs_[nrf24::kRegRfSetup] = 0x0E;
  }

  bool absent = false;                  ///< MISO floats high: every answer 0xFF, nothing takes effect
  bool miso_low = false;                ///< MISO stuck low: every answer 0x00 (the commands still act)
  bool corrupt_next_width = false;      ///< R_RX_PL_WID answers 33 once (a corrupt packet)
  std::function<void()> before_ce_low;  ///< runs once, just before CE goes low
  std::vector<Bytes> on_air;            ///< every payload that started a transmission, in order
  std::vector<std::string> violations;
  int batches = 0;
  int flushes_during_transmission = 0;

  std::uint8_t reg(std::uint8_t r) const { return regs_[r]; }
  const std::array<std::uint8_t, 5>& address(std::uint8_t r) const {
    return r == nrf24::kRegRxAddrP0 ? addr_p0_ : r == nrf24::kRegRxAddrP1 ? addr_p1_ : tx_addr_;
  }
  bool ce() const { return ce_; }
  bool ptx() const { return (regs_[nrf24::kRegConfig] & nrf24::kConfigPrimRx) == 0; }
  bool listening() const { return !ptx() && ce_ && (regs_[nrf24::kRegConfig] & nrf24::kConfigPwrUp) != 0; }
  bool transmitting() const { return transmitting_; }
  std::size_t rx_fifo() const { return rx_.size(); }
  std::size_t tx_fifo() const { return tx_.size(); }
  std::uint8_t flags() const { return flags_; }

  std::uint8_t status() const {
    const std::uint8_t pipe = rx_.empty() ? nrf24::kStatusRxPnoEmpty : static_cast<std::uint8_t>(1u << 1);
    return static_cast<std::uint8_t>(flags_ | pipe | (tx_.size() == 3 ? nrf24::kStatusTxFull : 0));
  }
  /// The IRQ pin is low while a flag is set whose CONFIG mask bit is clear.
  bool irq_low() const { return (flags_ & ~regs_[nrf24::kRegConfig] & 0x70u) != 0; }

  void set_ce(bool high) {
    if (high == ce_) return;
    if (!high && before_ce_low) {
      auto hook = std::move(before_ce_low);
      before_ce_low = nullptr;
      hook();
    }
    ce_ = high;
    update();
  }

  // --- The air.
  /// Ends the running transmission: acknowledged after `retries` retransmissions, or MAX_RT.
  void end_transmission(bool acknowledged, std::uint8_t retries = 0) {
    ASSERT_TRUE(transmitting_) << "no transmission to end";
    transmitting_ = false;
    if (acknowledged) {
      tx_.pop_front();
      arc_cnt_ = retries;
      flags_ |= nrf24::kStatusTxDs;
    } else {
      arc_cnt_ = regs_[nrf24::kRegSetupRetr] & 0x0Fu;
      flags_ |= nrf24::kStatusMaxRt;
    }
    update();
  }
  /// A packet for this node; false if the chip does not take it (not listening, RX FIFO full).
  bool deliver(const Bytes& payload) {
    if (!listening() || rx_.size() == 3) return false;
    rx_.push_back(payload);
    flags_ |= nrf24::kStatusRxDr;
    return true;
  }

  // --- SPI: one batch of DSPI frames.
  void transfer(const SpiBatch& b) {
    ++batches;
    bool selected = false;
    std::uint8_t command = 0;
    Bytes data;
    Bytes answer;
    for (std::size_t i = 0; i < b.frames; ++i) {
      const std::uint32_t frame = b.out[i];
      if ((frame & spi_frame::kSelect) == 0) violations.push_back("a frame without PCS0");
      const auto byte = spi_frame::byte_of(frame);
      std::uint8_t in = 0;
      if (!selected) {
        selected = true;
        command = byte;
        data.clear();
        answer = answer_for(command);
        in = status();
      } else {
        data.push_back(byte);
        in = data.size() <= answer.size() ? answer[data.size() - 1] : 0x00;
      }
      b.in[i] = absent ? 0xFFu : miso_low ? 0u : in;
      if ((frame & spi_frame::kKeepSelected) == 0) {
        selected = false;
        if (!absent) execute(command, data);
      }
    }
    if (selected) violations.push_back("a batch that ends with CSN low");
  }

 private:
  static bool is_address(std::uint8_t r) {
    return r == nrf24::kRegRxAddrP0 || r == nrf24::kRegRxAddrP1 || r == nrf24::kRegTxAddr;
  }
  std::array<std::uint8_t, 5>& address_ref(std::uint8_t r) {
    return r == nrf24::kRegRxAddrP0 ? addr_p0_ : r == nrf24::kRegRxAddrP1 ? addr_p1_ : tx_addr_;
  }

  Bytes answer_for(std::uint8_t command) {
    if (command < 0x20) {
      const std::uint8_t r = command & 0x1Fu;
      if (is_address(r)) {
        const auto& a = address_ref(r);
        return Bytes(a.begin(), a.end());
      }
      if (r == nrf24::kRegStatus) return {status()};
      if (r == nrf24::kRegObserveTx) return {static_cast<std::uint8_t>((plos_cnt_ << 4) | arc_cnt_)};
      if (r == nrf24::kRegFifoStatus) {
        return {static_cast<std::uint8_t>((tx_.size() == 3 ? 1u << 5 : 0u) | (tx_.empty() ? 1u << 4 : 0u) |
                                          (rx_.size() == 3 ? 1u << 1 : 0u) | (rx_.empty() ? 1u : 0u))};
      }
      return {regs_[r]};
    }
    if (command == nrf24::kCmdReadRxPayloadWidth) {
      if (corrupt_next_width && !rx_.empty()) {
        corrupt_next_width = false;
        return {33};
      }
      return {static_cast<std::uint8_t>(rx_.empty() ? 0 : rx_.front().size())};
    }
    if (command == nrf24::kCmdReadRxPayload) return rx_.empty() ? Bytes{} : rx_.front();
    return {};
  }

  void execute(std::uint8_t command, const Bytes& data) {
    if (command < 0x20) return;  // R_REGISTER
    if (command < 0x40) {        // W_REGISTER
      const std::uint8_t r = command & 0x1Fu;
      if (data.empty()) return violations.push_back("W_REGISTER without data");
      if (r == nrf24::kRegStatus) {
        flags_ = static_cast<std::uint8_t>(flags_ & ~(data[0] & 0x70u));
      } else if (is_address(r)) {
        if (data.size() != 5)
          violations.push_back("a 5-byte address written with " + std::to_string(data.size()));
        auto& a = address_ref(r);
        for (std::size_t i = 0; i < a.size() && i < data.size(); ++i) a[i] = data[i];
      } else {
        if (r == nrf24::kRegConfig && ce_ && ((regs_[r] ^ data[0]) & nrf24::kConfigPrimRx) != 0)
          violations.push_back("PRIM_RX changed with CE high");
        regs_[r] = data[0];
      }
      return update();
    }
    switch (command) {
      case nrf24::kCmdWriteTxPayload:
        if (data.empty() || data.size() > 32) return violations.push_back("W_TX_PAYLOAD of a bad length");
        if (tx_.size() == 3) return violations.push_back("W_TX_PAYLOAD to a full TX FIFO");
        tx_.push_back(data);
        return update();
      case nrf24::kCmdReadRxPayload:
        if (rx_.empty()) return violations.push_back("R_RX_PAYLOAD of an empty RX FIFO");
        if (data.size() != rx_.front().size()) {
          violations.push_back("R_RX_PAYLOAD of " + std::to_string(data.size()) + " bytes for a payload of " +
                               std::to_string(rx_.front().size()));
        }
        rx_.pop_front();
        return;
      case nrf24::kCmdFlushTx:
        if (transmitting_) {
          ++flushes_during_transmission;
          transmitting_ = false;
        }
        tx_.clear();
        return;
      case nrf24::kCmdFlushRx:
        rx_.clear();
        return;
      case nrf24::kCmdReadRxPayloadWidth:
      case nrf24::kCmdNop:
        return;
      default:
        violations.push_back("an unknown command " + std::to_string(command));
    }
  }

  /// PTX with CE high leaves Standby for TX mode when the TX FIFO holds a payload (and MAX_RT is clear).
  void update() {
    const bool powered = (regs_[nrf24::kRegConfig] & nrf24::kConfigPwrUp) != 0;
    if (!transmitting_ && ptx() && ce_ && powered && !tx_.empty() && (flags_ & nrf24::kStatusMaxRt) == 0) {
      transmitting_ = true;
      arc_cnt_ = 0;
      on_air.push_back(tx_.front());
    }
  }

  std::array<std::uint8_t, 0x20> regs_{};
  std::array<std::uint8_t, 5> addr_p0_{}, addr_p1_{}, tx_addr_{};
  std::deque<Bytes> rx_, tx_;
  bool ce_ = false;
  bool transmitting_ = false;
  std::uint8_t flags_ = 0;
  std::uint8_t arc_cnt_ = 0, plos_cnt_ = 0;
};

/// The board driver's part, as Nrf24Radio does it: CE, batches through the chip, the IRQ pin.
class Harness {
 public:
  explicit Harness(Nrf24Config config = {.own_link_address = 0x10, .peer_link_address = 0x01})
      : seq(config) {}

  Nrf24Model chip;
  Nrf24Sequencer seq;
  std::uint32_t now_ms = 1000;

  bool start() {
    chip.transfer(seq.configuration_batch());
    chip.transfer(seq.read_back_batch());
    const bool ok = seq.read_back_ok();
    if (ok) {
      chip.transfer(seq.enter_rx_batch());
      chip.set_ce(true);
    }
    seq.started();
    return ok;
  }
  void apply(Nrf24Sequencer::Step step) {
    for (int i = 0;; ++i) {
      if (i == 100) {
        ADD_FAILURE() << "the batches never end";
        return;
      }
      if (step.ce() == Nrf24Sequencer::Ce::kLow) chip.set_ce(false);
      if (step.ce() == Nrf24Sequencer::Ce::kHigh) chip.set_ce(true);
      if (step.action() == Nrf24Sequencer::Action::kRunDetached) {
        chip.transfer(seq.batch());
        chip.set_ce(true);  // the engine raises CE (and arms the pin) when the batch is over
        return;
      }
      if (step.action() != Nrf24Sequencer::Action::kRun) return;
      chip.transfer(seq.batch());
      step = seq.batch_done(now_ms);
    }
  }
  /// The level interrupt: serviced while the pin is low.
  void settle() {
    for (int i = 0; chip.irq_low(); ++i) {
      ASSERT_LT(i, 50) << "the IRQ pin stays low";
      apply(seq.service(true, now_ms));
    }
  }
  bool send(const Bytes& payload) {
    bool wake = false;
    const bool ok = seq.send(payload, wake);
    if (wake) apply(seq.service(chip.irq_low(), now_ms));
    settle();
    return ok;
  }
  void pass_ms(std::uint32_t ms) {
    for (std::uint32_t i = 0; i < ms; ++i) {
      ++now_ms;
      if (seq.timeout_due(now_ms)) apply(seq.service(chip.irq_low(), now_ms));  // poll()
      settle();
    }
  }
  void end_transmission(bool acknowledged, std::uint8_t retries = 0) {
    chip.end_transmission(acknowledged, retries);
    settle();
  }
  void deliver(const Bytes& payload) {
    ASSERT_TRUE(chip.deliver(payload));
    settle();
  }
  /// As Nrf24Radio::counters(): the batches here are over at once, so the pending counts are added first.
  hal::RadioCounters counters() const {
    seq.settle_counts();
    return seq.counters();
  }
  std::vector<Bytes> received() {
    std::vector<Bytes> out;
    std::array<std::uint8_t, hal::kRadioMaxPayload> buffer{};
    while (const std::size_t n = seq.receive(buffer)) out.emplace_back(buffer.begin(), buffer.begin() + n);
    return out;
  }
  /// Listening again with nothing pending: the state between payloads.
  void expect_idle_listening() {
    EXPECT_TRUE(chip.listening());
    EXPECT_FALSE(chip.irq_low());
    EXPECT_EQ(chip.tx_fifo(), 0u);
    EXPECT_EQ(chip.rx_fifo(), 0u);
    EXPECT_FALSE(seq.transmitting());
    EXPECT_TRUE(chip.violations.empty()) << chip.violations.front();
  }
};

Bytes payload(std::size_t n, std::uint8_t first) {
  Bytes p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(first + i);
  return p;
}

TEST(Nrf24Sequencer, ConfiguresTheChipAndListens) {
  Harness h({.own_link_address = 0x10, .peer_link_address = 0x01, .retransmit_delay_code = 2});
  ASSERT_TRUE(h.start());
  EXPECT_EQ(h.chip.reg(nrf24::kRegConfig), nrf24::kConfigRx);
  EXPECT_EQ(h.chip.reg(nrf24::kRegEnAa), 0x03);
  EXPECT_EQ(h.chip.reg(nrf24::kRegEnRxAddr), 0x03);
  EXPECT_EQ(h.chip.reg(nrf24::kRegSetupAw), 0x03);
  EXPECT_EQ(h.chip.reg(nrf24::kRegSetupRetr), (2u << 4) | 5u);
  EXPECT_EQ(h.chip.reg(nrf24::kRegRfCh), 76);
  EXPECT_EQ(h.chip.reg(nrf24::kRegRfSetup), 0x0E);
  EXPECT_EQ(h.chip.reg(nrf24::kRegFeature), nrf24::kFeatureEnDpl);
  EXPECT_EQ(h.chip.reg(nrf24::kRegDynpd), 0x03);
  const std::array<std::uint8_t, 5> own{0x10, 0x4B, 0x4C, 0x53, 0x54}, peer{0x01, 0x4B, 0x4C, 0x53, 0x54};
  EXPECT_EQ(h.chip.address(nrf24::kRegRxAddrP1), own);
  EXPECT_EQ(h.chip.address(nrf24::kRegRxAddrP0), peer);
  EXPECT_EQ(h.chip.address(nrf24::kRegTxAddr), peer);
  h.expect_idle_listening();
}

TEST(Nrf24Sequencer, RefusesEverySendWhenTheChipDoesNotAnswer) {
  Harness h;
  h.chip.absent = true;
  EXPECT_FALSE(h.start());
  EXPECT_FALSE(h.send(payload(4, 1)));
  EXPECT_EQ(h.counters().dropped, 1u);
  EXPECT_EQ(h.counters().sent, 0u);
  EXPECT_EQ(h.seq.service(true, h.now_ms).action(), Nrf24Sequencer::Action::kIdle);
}

TEST(Nrf24Sequencer, SendsAPayloadWithCeHighUntilTxDsThenListensAgain) {
  Harness h;
  ASSERT_TRUE(h.start());
  const int before = h.chip.batches;
  ASSERT_TRUE(h.send(payload(29, 7)));
  EXPECT_EQ(h.chip.batches - before, 1);  // W CONFIG (PTX) + W_TX_PAYLOAD in one (detached) batch
  ASSERT_EQ(h.chip.on_air.size(), 1u);
  EXPECT_EQ(h.chip.on_air[0], payload(29, 7));
  EXPECT_TRUE(h.chip.ce());  // held high: no pulse to time
  EXPECT_TRUE(h.seq.transmitting());
  h.end_transmission(true, 2);
  EXPECT_EQ(h.chip.batches - before, 2);  // one batch finishes it and switches back to PRX
  h.expect_idle_listening();
  const hal::RadioCounters c = h.counters();
  EXPECT_EQ(c.sent, 1u);
  EXPECT_EQ(c.retries, 2u);
  EXPECT_EQ(c.losses, 0u);
  EXPECT_EQ(c.dropped, 0u);
}

TEST(Nrf24Sequencer, SendsQueuedPayloadsOnceEachInOrderWithoutSpiWhileOnAir) {
  Harness h;
  ASSERT_TRUE(h.start());
  ASSERT_TRUE(h.send(payload(10, 1)));
  const int batches = h.chip.batches;
  ASSERT_TRUE(h.send(payload(20, 2)));
  ASSERT_TRUE(h.send(payload(32, 3)));
  EXPECT_EQ(h.chip.batches, batches);  // the chip is busy on air: nothing to tell it yet
  ASSERT_TRUE(h.send(payload(5, 4)));  // three queued behind the one on air
  h.end_transmission(true, 0);
  h.end_transmission(true, 1);
  h.end_transmission(true, 0);
  h.end_transmission(true, 3);
  ASSERT_EQ(h.chip.on_air.size(), 4u);
  EXPECT_EQ(h.chip.on_air[0], payload(10, 1));
  EXPECT_EQ(h.chip.on_air[1], payload(20, 2));
  EXPECT_EQ(h.chip.on_air[2], payload(32, 3));
  EXPECT_EQ(h.chip.on_air[3], payload(5, 4));
  EXPECT_EQ(h.chip.batches - batches, 4);  // each finishing batch carries the next payload
  h.expect_idle_listening();
  EXPECT_EQ(h.counters().retries, 4u);
  EXPECT_EQ(h.counters().sent, 4u);
}

TEST(Nrf24Sequencer, DropsASendWhenTheQueueIsFull) {
  Harness h;
  ASSERT_TRUE(h.start());
  // The first payload's slot is freed once its batch is done, so three more fit behind it.
  for (std::uint8_t i = 0; i < 4; ++i) ASSERT_TRUE(h.send(payload(8, i)));
  EXPECT_FALSE(h.send(payload(8, 9)));
  EXPECT_FALSE(h.send(Bytes{}));
  EXPECT_FALSE(h.send(payload(33, 0)));
  EXPECT_EQ(h.counters().dropped, 3u);
  EXPECT_EQ(h.counters().sent, 4u);
}

TEST(Nrf24Sequencer, MaxRtIsALossAndTheNextPayloadGoesOnAirOnce) {
  Harness h;
  ASSERT_TRUE(h.start());
  ASSERT_TRUE(h.send(payload(12, 1)));
  ASSERT_TRUE(h.send(payload(12, 50)));
  h.end_transmission(false);  // MAX_RT after ARC = 5 retransmissions; the payload stays in the FIFO
  // FLUSH_TX before MAX_RT is cleared: cleared first, the chip (CE high) would send the old payload again.
  ASSERT_EQ(h.chip.on_air.size(), 2u);
  EXPECT_EQ(h.chip.on_air[1], payload(12, 50));
  h.end_transmission(true, 1);
  EXPECT_EQ(h.chip.on_air.size(), 2u);
  h.expect_idle_listening();
  EXPECT_EQ(h.counters().losses, 1u);
  EXPECT_EQ(h.counters().retries, 6u);
}

TEST(Nrf24Sequencer, ATransmissionThatNeverEndsIsALossAfterTheTimeout) {
  Harness h;  // tx_timeout_ms 10
  ASSERT_TRUE(h.start());
  ASSERT_TRUE(h.send(payload(6, 1)));
  h.pass_ms(9);
  EXPECT_TRUE(h.seq.transmitting());
  EXPECT_EQ(h.counters().losses, 0u);
  h.pass_ms(1);
  EXPECT_EQ(h.counters().losses, 1u);
  EXPECT_EQ(h.chip.flushes_during_transmission, 1);
  h.expect_idle_listening();
  ASSERT_TRUE(h.send(payload(6, 9)));  // and the radio still works
  h.end_transmission(true);
  EXPECT_EQ(h.chip.on_air.back(), payload(6, 9));
  h.expect_idle_listening();
}

TEST(Nrf24Sequencer, NothingRunsWithoutAnEvent) {
  Harness h;
  ASSERT_TRUE(h.start());
  const int batches = h.chip.batches;
  EXPECT_EQ(h.seq.service(false, h.now_ms).action(), Nrf24Sequencer::Action::kIdle);
  h.pass_ms(100);
  EXPECT_FALSE(h.seq.timeout_due(h.now_ms));
  EXPECT_EQ(h.chip.batches, batches);
}

TEST(Nrf24Sequencer, ReceivesPayloadsInOrder) {
  Harness h;
  ASSERT_TRUE(h.start());
  const int before = h.chip.batches;
  h.deliver(payload(17, 3));
  EXPECT_EQ(h.chip.batches - before, 2);  // R_RX_PL_WID, then R_RX_PAYLOAD + W STATUS + R_RX_PL_WID
  // Three at once (the chip's FIFO depth) before the handler runs.
  ASSERT_TRUE(h.chip.deliver(payload(1, 100)));
  ASSERT_TRUE(h.chip.deliver(payload(32, 0)));
  ASSERT_TRUE(h.chip.deliver(payload(9, 200)));
  h.settle();
  const std::vector<Bytes> got = h.received();
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0], payload(17, 3));
  EXPECT_EQ(got[1], payload(1, 100));
  EXPECT_EQ(got[2], payload(32, 0));
  EXPECT_EQ(got[3], payload(9, 200));
  h.expect_idle_listening();
  EXPECT_EQ(h.seq.rx_overflows(), 0u);
}

TEST(Nrf24Sequencer, CountsPayloadsReceivedWhileTheQueueIsFull) {
  Harness h;
  ASSERT_TRUE(h.start());
  for (std::uint8_t i = 0; i < 11; ++i) h.deliver(payload(4, i));
  EXPECT_EQ(h.seq.rx_overflows(), 3u);
  const std::vector<Bytes> got = h.received();
  ASSERT_EQ(got.size(), Nrf24Sequencer::kRxQueue);
  for (std::uint8_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], payload(4, i));
  h.expect_idle_listening();
  h.deliver(payload(4, 77));  // room again
  EXPECT_EQ(h.received(), std::vector<Bytes>{payload(4, 77)});
}

TEST(Nrf24Sequencer, FlushesTheRxFifoOnACorruptWidth) {
  Harness h;
  ASSERT_TRUE(h.start());
  h.chip.corrupt_next_width = true;
  h.deliver(payload(8, 1));
  EXPECT_TRUE(h.received().empty());
  h.expect_idle_listening();
  h.deliver(payload(8, 2));
  EXPECT_EQ(h.received(), std::vector<Bytes>{payload(8, 2)});
}

TEST(Nrf24Sequencer, APayloadReceivedAsTheChipSwitchesToTransmitIsNotLost) {
  Harness h;
  ASSERT_TRUE(h.start());
  // The packet lands just before CE goes low for the switch to PTX: RX_DR is set, and masked in PTX.
  h.chip.before_ce_low = [&] { ASSERT_TRUE(h.chip.deliver(payload(11, 40))); };
  ASSERT_TRUE(h.send(payload(3, 1)));
  EXPECT_EQ(h.chip.on_air.size(), 1u);
  EXPECT_FALSE(h.chip.irq_low());  // RX_DR masked in PTX: the transmission is not cut short
  EXPECT_EQ(h.chip.rx_fifo(), 1u);
  EXPECT_TRUE(h.received().empty());
  h.end_transmission(true);  // the batch back to PRX sees the RX FIFO through its R_RX_PL_WID
  EXPECT_EQ(h.received(), std::vector<Bytes>{payload(11, 40)});
  h.expect_idle_listening();
  EXPECT_EQ(h.chip.on_air.size(), 1u);
}

TEST(Nrf24Sequencer, ReceivesWhileAPayloadWaitsAndSendsItAfterwards) {
  Harness h;
  ASSERT_TRUE(h.start());
  ASSERT_TRUE(h.chip.deliver(payload(20, 5)));  // the pin is low, not yet serviced
  ASSERT_TRUE(h.send(payload(4, 8)));           // the service reads the payload first, then sends
  EXPECT_EQ(h.received(), std::vector<Bytes>{payload(20, 5)});
  ASSERT_EQ(h.chip.on_air.size(), 1u);
  EXPECT_EQ(h.chip.on_air[0], payload(4, 8));
  h.end_transmission(true);
  h.expect_idle_listening();
}

// The batch back to PRX is detached (no completion interrupt): its counts are added at the next entry or by
// settle_counts() (Nrf24Radio::counters()), once each.
TEST(Nrf24Sequencer, CountsTheBatchBackToRxAtTheNextEntryOrWhenAskedOnce) {
  Harness h;
  ASSERT_TRUE(h.start());
  ASSERT_TRUE(h.send(payload(9, 1)));
  h.end_transmission(true, 3);
  h.expect_idle_listening();
  EXPECT_EQ(h.seq.counters().retries, 0u);  // not yet: the batch's answer waits for the next entry
  ASSERT_TRUE(h.send(payload(9, 2)));       // the next entry counts it
  EXPECT_EQ(h.seq.counters().retries, 3u);
  h.end_transmission(false, 5);  // MAX_RT after ARC (5) retransmissions
  EXPECT_EQ(h.seq.counters().losses, 0u);
  hal::RadioCounters c = h.counters();  // asked: counted now
  EXPECT_EQ(c.retries, 8u);
  EXPECT_EQ(c.losses, 1u);
  c = h.counters();  // and once only
  EXPECT_EQ(c.retries, 8u);
  EXPECT_EQ(c.losses, 1u);
  h.deliver(payload(5, 3));  // the next entry after a settle adds nothing more
  c = h.counters();
  EXPECT_EQ(c.retries, 8u);
  EXPECT_EQ(c.losses, 1u);
  EXPECT_EQ(c.sent, 2u);
  h.expect_idle_listening();
}

// A payload that reached the RX FIFO as the chip switched to PTX is in the answer of the batch back to PRX;
// if the pin did not show its (then unmasked) RX_DR, the next entry (here send()'s, the pin high) reads it
// from that answer before anything else.
TEST(Nrf24Sequencer, ReadsAPayloadTheBatchBackToRxFoundAtTheNextEntryWithThePinHigh) {
  Harness h;
  ASSERT_TRUE(h.start());
  h.chip.before_ce_low = [&] { ASSERT_TRUE(h.chip.deliver(payload(11, 40))); };
  ASSERT_TRUE(h.send(payload(3, 1)));
  h.chip.before_ce_low = nullptr;
  h.chip.end_transmission(true, 0);
  h.apply(h.seq.service(true, h.now_ms));  // TX_DS: the detached batch back to PRX, nothing more
  EXPECT_TRUE(h.received().empty());
  EXPECT_EQ(h.chip.rx_fifo(), 1u);
  bool wake = false;
  ASSERT_TRUE(h.seq.send(payload(4, 9), wake));
  ASSERT_TRUE(wake);
  h.apply(h.seq.service(false, h.now_ms));  // as if the pin were high
  EXPECT_EQ(h.received(), std::vector<Bytes>{payload(11, 40)});
  EXPECT_EQ(h.chip.rx_fifo(), 0u);
  ASSERT_EQ(h.chip.on_air.size(), 2u);  // and then the payload queued
  EXPECT_EQ(h.chip.on_air[1], payload(4, 9));
  h.end_transmission(true);
  h.expect_idle_listening();
}

// The TX slots keep their frames between uses: a payload longer than the slot's last one must not carry
// that one's last frame (CSN up) or the R_RX_PL_WID written after it into its own frames.
TEST(Nrf24Sequencer, ALongerPayloadInASlotCarriesNothingOfTheShorterOneBefore) {
  Harness h;
  ASSERT_TRUE(h.start());
  std::vector<Bytes> sent;
  for (const std::size_t n : {1, 32, 2, 31, 5, 20, 1, 4, 13, 29, 32, 1}) {
    // Four at once, each slot once with this length: the first goes on air, the other three are written
    // by the batches that finish the one before (their R_RX_PL_WID after them, in the slot).
    for (int slot = 0; slot < 4; ++slot) {
      sent.push_back(payload(n, static_cast<std::uint8_t>(0x80 + n + static_cast<std::size_t>(slot))));
      ASSERT_TRUE(h.send(sent.back()));
    }
    for (int slot = 0; slot < 4; ++slot) h.end_transmission(true);
  }
  EXPECT_EQ(h.chip.on_air, sent);
  h.expect_idle_listening();
}

// send() stores the payload bytes into the W_TX_PAYLOAD frames and receive() takes them out of the frames:
// every length (the unrolled steps, the tail, the last frame that ends the command), every alignment of the
// caller's buffer, bytes whose high bits would show a wrong shift.
TEST(Nrf24Sequencer, SendsAndReceivesEveryLengthFromEveryAlignmentByteExact) {
  Harness h;
  ASSERT_TRUE(h.start());
  std::vector<Bytes> sent;
  for (std::size_t n = 1; n <= hal::kRadioMaxPayload; ++n) {
    for (std::size_t offset = 0; offset < 4; ++offset) {
      Bytes storage(offset + n + 4, 0xA5);
      for (std::size_t i = 0; i < n; ++i)
        storage[offset + i] = static_cast<std::uint8_t>(0xF1u - 37u * (n + i));
      const Bytes p(storage.begin() + static_cast<std::ptrdiff_t>(offset),
                    storage.begin() + static_cast<std::ptrdiff_t>(offset + n));
      bool wake = false;
      ASSERT_TRUE(h.seq.send(std::span<const std::uint8_t>(storage).subspan(offset, n), wake));
      ASSERT_TRUE(wake);
      h.apply(h.seq.service(h.chip.irq_low(), h.now_ms));
      h.settle();
      ASSERT_EQ(h.chip.on_air.size(), sent.size() + 1);
      EXPECT_EQ(h.chip.on_air.back(), p) << n << " bytes at offset " << offset;
      sent.push_back(p);
      h.end_transmission(true);
      h.deliver(p);
      std::array<std::uint8_t, hal::kRadioMaxPayload> out{};
      out.fill(0x5A);
      ASSERT_EQ(h.seq.receive(out), n);
      EXPECT_EQ(Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n)), p)
          << n << " bytes at offset " << offset;
      for (std::size_t i = n; i < out.size(); ++i)
        ASSERT_EQ(out[i], std::uint8_t{0x5A}) << "written past the payload";
      h.expect_idle_listening();
    }
  }
}

// A chip that stops answering after the start (unplugged, without power, MISO stuck): the answers of a flag
// clear or an RX flush ask for the same again, which used to alternate for ever at the radio's interrupt
// priority. The sequencer stops instead: CE low, nothing on air, every later send() refused and counted.
void expect_stopped(Harness& h, int batches_before) {
  EXPECT_LE(h.chip.batches - batches_before, 4);
  EXPECT_FALSE(h.chip.ce());
  EXPECT_FALSE(h.seq.transmitting());
  EXPECT_FALSE(h.seq.timeout_due(h.now_ms + 1000));
  const std::uint32_t dropped = h.counters().dropped;
  bool wake = true;
  EXPECT_FALSE(h.seq.send(payload(5, 1), wake));
  EXPECT_FALSE(wake);
  EXPECT_EQ(h.counters().dropped, dropped + 1);
  EXPECT_NE(h.seq.service(true, h.now_ms).action(), Nrf24Sequencer::Action::kRun);
}

TEST(Nrf24Sequencer, StopsWhenTheChipAnswersAllOnesAfterTheStart) {
  Harness h;
  ASSERT_TRUE(h.start());
  ASSERT_TRUE(h.send(payload(4, 1)));
  h.end_transmission(true);
  h.expect_idle_listening();
  h.chip.absent = true;  // STATUS 0xFF: every flag "set", bit 7 (reserved, 0 on a chip) too
  const int before = h.chip.batches;
  h.apply(h.seq.service(true, h.now_ms));
  expect_stopped(h, before);
}

TEST(Nrf24Sequencer, StopsWhenTheChipAnswersAllZerosAfterTheStart) {
  Harness h;
  ASSERT_TRUE(h.start());
  h.chip.miso_low = true;  // STATUS 0x00 and width 0: "a payload of no bytes in pipe 0", flushed
  const int before = h.chip.batches;
  h.apply(h.seq.service(true, h.now_ms));
  expect_stopped(h, before);
}

TEST(Nrf24Sequencer, StopsWhenTheChipGoesSilentDuringATransmission) {
  Harness h;
  ASSERT_TRUE(h.start());
  ASSERT_TRUE(h.send(payload(4, 1)));
  ASSERT_TRUE(h.send(payload(4, 2)));  // queued behind the one on air
  h.chip.absent = true;
  const int before = h.chip.batches;
  h.apply(h.seq.service(true, h.now_ms));  // "TX_DS": the next payload, back to PRX, then the clears
  EXPECT_LE(h.chip.batches - before, 8);
  h.apply(h.seq.service(false, h.now_ms));  // the entry after the batch back to PRX
  expect_stopped(h, before + 4);
}

TEST(Nrf24Sequencer, TwoCorruptWidthsApartAreNotAStoppedChip) {
  Harness h;
  ASSERT_TRUE(h.start());
  h.chip.corrupt_next_width = true;
  h.deliver(payload(8, 1));
  h.deliver(payload(8, 2));
  h.chip.corrupt_next_width = true;
  h.deliver(payload(8, 3));
  EXPECT_EQ(h.received(), std::vector<Bytes>{payload(8, 2)});
  h.expect_idle_listening();
  ASSERT_TRUE(h.send(payload(6, 9)));
  h.end_transmission(true);
  EXPECT_EQ(h.chip.on_air.back(), payload(6, 9));
  h.expect_idle_listening();
}

}  // namespace
}  // namespace ts::firmware::k64f
