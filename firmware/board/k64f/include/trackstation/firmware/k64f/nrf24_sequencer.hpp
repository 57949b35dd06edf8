#pragma once
// The nRF24L01+ driver's logic without the hardware (nRF24L01+ Product Specification 1.0: SPI commands,
// register map, Enhanced ShockBurst, the IRQ pin): the software queues and counters behind hal::Radio, the
// chip's start-up configuration, and the state machine that decides which SPI commands to issue and reads
// their answers. It touches no register: it hands the board's SPI engine batches of frames (several nRF24
// commands, CSN deasserted between them) and tells it where CE goes; the engine (Nrf24Radio on the K64F's
// DSPI1 + eDMA) runs a batch and calls batch_done(). Compiled for the host too and tested there against a
// model of the chip (tests/firmware_cross/nrf24_sequencer_test.cpp).
//
// Radio mode: both ends listen (PRX, CE high) and switch to PTX for their queued payloads: CE low, W CONFIG
// (PTX) + W_TX_PAYLOAD in one batch, CE high when it is done. CE stays high until TX_DS or MAX_RT (the chip
// sends the payload, then idles in Standby-II), so there is no CE pulse to time; a payload queued meanwhile
// is written in the same batch that finishes the previous one and goes on air at once. In PTX the RX_DR
// interrupt is masked, so the IRQ pin then means "transmission over" and the finishing batch needs no
// STATUS read first: R OBSERVE_TX (STATUS + ARC_CNT), FLUSH_TX (MAX_RT leaves the payload; after TX_DS the
// FIFO is already empty), W STATUS (TX_DS | MAX_RT), then the next payload or W CONFIG (PRX) with CE low.
// The batch back to PRX is detached like the switch to PTX (the engine raises CE at its end): its answer
// (the counts, its R_RX_PL_WID) is taken at the next service() or by settle_counts().
// Every batch ends with R_RX_PL_WID, whose STATUS (RX_P_NO: RX FIFO empty or not) and width decide the next
// batch: R_RX_PAYLOAD + W STATUS (RX_DR) + R_RX_PL_WID for each waiting payload (the specification's order:
// read, clear RX_DR, look again).
//
// Frames are 32-bit words in the DSPI's PUSHR layout (K64 reference manual, chapter "Serial Peripheral
// Interface (SPI)", PUSHR in master mode): CONT [31] keeps PCS asserted after the frame, PCS [21:16] selects
// PCS0 (the nRF24's CSN), TXDATA [7:0]; the engine moves them unchanged and the received frames come back
// as POPR words (RXDATA [7:0]). Payload queue slots hold frames, so neither direction copies a payload in an
// interrupt: send() writes the frames of W_TX_PAYLOAD into its TX slot, the DMA reads R_RX_PAYLOAD's answer
// straight into an RX slot, and receive() takes the bytes out of the frames.
//
// Context: send(), receive(), counters(), rx_overflows() and timeout_due() from the main loop; service() and
// batch_done() from the radio's interrupt handlers, which must not preempt each other (one priority); the
// start-up calls from main() before the interrupts are enabled. Times in ms of the caller's clock.

#include <array>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "trackstation/firmware/hal/radio.hpp"

namespace ts::firmware::k64f {

/// nRF24L01+ Product Specification 1.0, "SPI commands" and "Register map".
namespace nrf24 {
inline constexpr std::uint8_t kCmdReadRegister = 0x00;   // | register
inline constexpr std::uint8_t kCmdWriteRegister = 0x20;  // | register
inline constexpr std::uint8_t kCmdReadRxPayload = 0x61;
inline constexpr std::uint8_t kCmdWriteTxPayload = 0xA0;
inline constexpr std::uint8_t kCmdFlushTx = 0xE1;
inline constexpr std::uint8_t kCmdFlushRx = 0xE2;
inline constexpr std::uint8_t kCmdReadRxPayloadWidth = 0x60;
inline constexpr std::uint8_t kCmdNop = 0xFF;

// MASK_RX_DR [6], MASK_TX_DS [5], MASK_MAX_RT [4], EN_CRC [3], CRCO [2], PWR_UP [1], PRIM_RX [0]
inline constexpr std::uint8_t kRegConfig = 0x00;
inline constexpr std::uint8_t kRegEnAa = 0x01;
inline constexpr std::uint8_t kRegEnRxAddr = 0x02;
inline constexpr std::uint8_t kRegSetupAw = 0x03;    // 0b11: 5-byte addresses
inline constexpr std::uint8_t kRegSetupRetr = 0x04;  // ARD [7:4], ARC [3:0]
inline constexpr std::uint8_t kRegRfCh = 0x05;
inline constexpr std::uint8_t kRegRfSetup = 0x06;  // RF_DR_LOW [5], RF_DR_HIGH [3], RF_PWR [2:1]
inline constexpr std::uint8_t kRegStatus =
    0x07;  // RX_DR [6], TX_DS [5], MAX_RT [4], RX_P_NO [3:1], TX_FULL [0]
inline constexpr std::uint8_t kRegObserveTx = 0x08;  // PLOS_CNT [7:4], ARC_CNT [3:0]
inline constexpr std::uint8_t kRegRxAddrP0 = 0x0A;
inline constexpr std::uint8_t kRegRxAddrP1 = 0x0B;
inline constexpr std::uint8_t kRegTxAddr = 0x10;
inline constexpr std::uint8_t kRegFifoStatus = 0x17;  // TX_FULL [5], TX_EMPTY [4], RX_FULL [1], RX_EMPTY [0]
inline constexpr std::uint8_t kRegDynpd = 0x1C;
inline constexpr std::uint8_t kRegFeature = 0x1D;  // EN_DPL [2], EN_ACK_PAY [1], EN_DYN_ACK [0]

inline constexpr std::uint8_t kConfigMaskRxDr = 1u << 6;
inline constexpr std::uint8_t kConfigMaskTxDs = 1u << 5;
inline constexpr std::uint8_t kConfigMaskMaxRt = 1u << 4;
inline constexpr std::uint8_t kConfigPwrUp = 1u << 1;
inline constexpr std::uint8_t kConfigBase =
    (1u << 3) | (1u << 2) | kConfigPwrUp;  // CRC on, 2 bytes, powered up
inline constexpr std::uint8_t kConfigPrimRx = 1u << 0;
inline constexpr std::uint8_t kConfigRx = kConfigBase | kConfigPrimRx;
inline constexpr std::uint8_t kConfigTx =
    kConfigBase | kConfigMaskRxDr;  // PTX: the IRQ pin is TX_DS / MAX_RT
inline constexpr std::uint8_t kStatusRxDr = 1u << 6;
inline constexpr std::uint8_t kStatusTxDs = 1u << 5;
inline constexpr std::uint8_t kStatusMaxRt = 1u << 4;
inline constexpr std::uint8_t kStatusRxPnoMask = 0x7u << 1;
inline constexpr std::uint8_t kStatusRxPnoEmpty = 0x7u << 1;  // RX_P_NO = 111: RX FIFO empty
inline constexpr std::uint8_t kStatusTxFull = 1u << 0;
inline constexpr std::uint8_t kPipes01 = 0x03;
inline constexpr std::uint8_t kSetupAw5Bytes = 0x03;
inline constexpr std::uint8_t kRfSetup2MbpsZeroDbm = (1u << 3) | (0x3u << 1);
inline constexpr std::uint8_t kFeatureEnDpl = 1u << 2;
inline constexpr std::size_t kAddressBytes = 5;
}  // namespace nrf24

/// SPI frames in the DSPI's PUSHR layout (see the file comment); bytes shift out MSB first.
namespace spi_frame {
inline constexpr std::uint32_t kKeepSelected = 1u << 31;  // PUSHR CONT
inline constexpr std::uint32_t kSelect = 1u << 16;        // PUSHR PCS0
/// A byte of a command that goes on: CSN stays low after it.
constexpr std::uint32_t more(std::uint8_t byte) {
  return kKeepSelected | kSelect | byte;
}
/// The last byte of a command: CSN goes high after it.
constexpr std::uint32_t last(std::uint8_t byte) {
  return kSelect | byte;
}
/// The byte a received frame (POPR) carries.
constexpr std::uint8_t byte_of(std::uint32_t frame) {
  return static_cast<std::uint8_t>(frame & 0xFFu);
}
}  // namespace spi_frame

struct Nrf24Config {
  std::uint8_t own_link_address = 0;       ///< link::address of this node (bridge 0x01, robot 0x10 + id)
  std::uint8_t peer_link_address = 0;      ///< link::address of the other end
  std::uint8_t channel = 76;               ///< RF_CH: 2400 + channel MHz
  std::uint8_t retransmit_delay_code = 1;  ///< ARD: (code + 1) x 250 us; the two ends should differ
  std::uint8_t retransmit_count = 5;       ///< ARC: 0..15 automatic retransmissions
  std::uint32_t tx_timeout_ms = 10;        ///< a transmission with no TX_DS/MAX_RT by then is a loss
};

/// One SPI transfer: frames out[0..frames) shifted out, the frames shifted in stored to in[0..frames).
struct SpiBatch {
  const std::uint32_t* out = nullptr;
  std::uint32_t* in = nullptr;
  std::size_t frames = 0;
};

class Nrf24Sequencer {
 public:
  static constexpr std::array<std::uint8_t, 4> kAddressBase{0x4B, 0x4C, 0x53, 0x54};  // "TSLK" backwards
  static constexpr std::size_t kTxQueue = 3;  ///< like the chip's TX FIFO
  static constexpr std::size_t kRxQueue = 8;

  /// Where CE goes before the step's batch starts (or, for kIdle, now).
  enum class Ce : std::uint8_t { kKeep, kLow, kHigh };
  /// kRun: apply ce, start batch(), call batch_done() when it is over. kRunDetached: apply ce, start
  /// batch(); when it is over the engine itself raises CE and arms the IRQ pin, and no batch_done() follows:
  /// the sequencer is idle at once (the switch to PTX, after which nothing can ask for a service until the
  /// transmission ends, and the switch back to PRX, answered at the next service()); the engine must not
  /// call service() before such a batch is over. kIdle: apply ce; nothing runs until the next service().
  /// kBusy: a batch is running; its batch_done() will look at everything again. Also the answer when the
  /// chip has stopped answering (chip_lost(): ce is kLow then, and nothing runs again).
  enum class Action : std::uint8_t { kBusy, kRun, kRunDetached, kIdle };
  /// What the board does next; for kRun the batch is batch().
  /// Both fields in one integer, so that GCC returns it in a register (as a struct of two bytes it went
  /// through the stack at every return: a store, two loads and two bit inserts per call level).
  class Step {
   public:
    constexpr Step(Action action = Action::kIdle, Ce ce = Ce::kKeep)
        : bits_(static_cast<std::uint16_t>(static_cast<unsigned>(action) | static_cast<unsigned>(ce) << 8)) {}
    constexpr Action action() const { return static_cast<Action>(bits_ & 0xFFu); }
    constexpr Ce ce() const { return static_cast<Ce>(bits_ >> 8); }

   private:
    std::uint16_t bits_;
  };

  explicit Nrf24Sequencer(const Nrf24Config& config);
  Nrf24Sequencer(const Nrf24Sequencer&) = delete;
  Nrf24Sequencer& operator=(const Nrf24Sequencer&) = delete;

  // --- Start-up, in this order (main(), CE low, the chip out of its 100 ms power-on reset).
  /// The whole configuration, powered down: EN_AA, EN_RXADDR (pipes 0, 1), SETUP_AW (5 bytes), SETUP_RETR,
  /// RF_CH, RF_SETUP (2 Mbit/s, 0 dBm), FEATURE (EN_DPL), DYNPD (pipes 0, 1), the three addresses, FLUSH_TX,
  /// FLUSH_RX, the STATUS flags cleared.
  SpiBatch configuration_batch();
  /// R RF_CH, R SETUP_AW, R FEATURE.
  SpiBatch read_back_batch();
  /// After read_back_batch() ran: whether the chip holds the configuration (false: absent or miswired).
  bool read_back_ok();
  /// W CONFIG (PRX, powered up); then the caller waits for the oscillator (1.5 ms), raises CE and calls
  /// started(). Until then every send() is refused.
  SpiBatch enter_rx_batch();
  void started();

  // --- Main loop.
  /// Queues a payload (1..32 bytes) as W_TX_PAYLOAD frames; false (counted as dropped) when not started,
  /// empty, too long or the queue is full. wake: the caller must run service() (pend the interrupt);
  /// false while a payload is on air (the batch that finishes it sends this one).
  bool send(std::span<const std::uint8_t> payload, bool& wake);
  std::size_t receive(std::span<std::uint8_t, hal::kRadioMaxPayload> out);
  /// The counters. A transmission's retries and loss are counted when the batch that finished it is over:
  /// at the sequencer's next entry, or by settle_counts() (which the engine calls before this, with the
  /// radio's interrupts masked, once the batch is over).
  hal::RadioCounters counters() const;
  /// Counts the transmission the detached batch back to PRX finished, if not yet counted. Only when that
  /// batch is over and with the radio's interrupts masked (or from them). Const: the counts were decided
  /// by the chip's answer; this only adds them.
  void settle_counts() const;
  std::uint32_t rx_overflows() const { return rx_overflows_.load(std::memory_order_relaxed); }
  /// A transmission has been on air for tx_timeout_ms without TX_DS/MAX_RT: service() should run.
  bool timeout_due(std::uint32_t now_ms) const {
    return on_air_.load(std::memory_order_relaxed) &&
           now_ms - tx_started_ms_.load(std::memory_order_relaxed) >= config_.tx_timeout_ms;
  }

  // --- Interrupt handlers.
  /// An event: the IRQ pin low (irq_asserted) or a pended request (send(), the timeout).
  Step service(bool irq_asserted, std::uint32_t now_ms);
  /// The batch of the last kRun step is over (its in frames written).
  Step batch_done(std::uint32_t now_ms);
  /// The batch of the last kRun step.
  const SpiBatch& batch() const { return batch_; }

  /// Radio mode as the sequencer has put it (PTX from the payload write until the transmission is over).
  bool transmitting() const { return on_air_.load(std::memory_order_relaxed); }

  // Frame layout of the queue slots (frames, not bytes).
  static constexpr std::size_t kTxPrefix = 5;  // room for R OBSERVE_TX, FLUSH_TX, W STATUS before the payload
  static constexpr std::size_t kTxPayloadAt = kTxPrefix;  // W_TX_PAYLOAD's command frame
  static constexpr std::size_t kTailFrames = 2;           // R_RX_PL_WID
  static constexpr std::size_t kTxFrames = kTxPrefix + 1 + hal::kRadioMaxPayload + kTailFrames;
  static constexpr std::size_t kRxSuffix = 2 + kTailFrames;  // W STATUS (RX_DR), R_RX_PL_WID
  static constexpr std::size_t kRxFrames = 1 + hal::kRadioMaxPayload + kRxSuffix;
  static constexpr std::size_t kMiscFrames = 48;
  /// Where in misc_in_ the recovery batches (flag clear, RX flush: 4 and 5 frames) answer, apart from every
  /// other runtime batch's answer (frames 0..9), so that the next one can tell (chip_lost()).
  static constexpr std::size_t kRecoveryIn = kMiscFrames - 8;
  /// The batch back to PRX: R OBSERVE_TX, FLUSH_TX, W STATUS, W CONFIG, R_RX_PL_WID.
  static constexpr std::size_t kBackToRxFrames = kTxPrefix + 2 + kTailFrames;

 private:
  enum class Mode : std::uint8_t { kStandby, kRx, kTx };
  enum class Flight : std::uint8_t { kNone, kOther, kRead, kFinishTx };

  struct TxSlot {
    std::uint8_t size = 0;
    std::array<std::uint32_t, kTxFrames> frames{};
  };
  struct RxSlot {
    std::uint8_t size = 0;
    std::array<std::uint32_t, kRxFrames> frames{};
  };
  // Single producer, single consumer: the main loop and the interrupt handlers on one core, so the
  // indices need atomicity and compiler ordering only (signal fences, as between a thread and its signal
  // handler), not the hardware barriers of acquire/release between cores.
  template <typename Slot, std::size_t N>
  struct Queue {
    // The free-running indices map to slots by % N, which stays in order across their 2^32 wrap only when
    // N divides 2^32.
    static_assert(N >= 1 && (N & (N - 1)) == 0, "Queue: N must be a power of two");
    std::array<Slot, N> slots{};
    std::atomic<std::uint32_t> head{0}, tail{0};
    std::uint32_t size() const {
      const std::uint32_t n = head.load(std::memory_order_relaxed) - tail.load(std::memory_order_relaxed);
      std::atomic_signal_fence(std::memory_order_acquire);
      return n;
    }
    bool full() const { return size() >= N; }
    bool empty() const { return size() == 0; }
    Slot& back() { return slots[head.load(std::memory_order_relaxed) % N]; }
    Slot& front() { return slots[tail.load(std::memory_order_relaxed) % N]; }
    void commit_push() {
      std::atomic_signal_fence(std::memory_order_release);
      head.store(head.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
    }
    void commit_pop() {
      std::atomic_signal_fence(std::memory_order_release);
      tail.store(tail.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
    }
  };

  bool timed_out(std::uint32_t now_ms) const;
  [[gnu::noinline]] Step after_back_to_rx(bool irq_asserted, std::uint32_t now_ms);
  Step decide(std::uint8_t status, std::uint8_t width, std::uint32_t now_ms, Ce ce);
  Step run(Flight flight, Ce ce, const std::uint32_t* out, std::uint32_t* in, std::size_t frames);
  SpiBatch batch_{};
  Step probe(Ce ce);
  Step read_payload(std::uint8_t width, Ce ce);
  Step flush_rx(Ce ce);
  Step clear_flags(std::uint8_t flags, Ce ce);
  bool answered_by_recovery() const;
  Step chip_lost();
  Step start_tx(std::uint32_t now_ms);
  Step finish_tx(bool timeout, std::uint32_t now_ms, Ce ce);

  Nrf24Config config_;
  bool ok_ = false;  // start-up only
  // started() with the chip configured; cleared by chip_lost() (ISR), read by send()
  std::atomic<bool> running_{false};
  Mode mode_ = Mode::kStandby;  // ISR
  // The batch in flight (ISR).
  bool busy_ = false;
  Flight flight_ = Flight::kNone;
  std::uint32_t* in_ = nullptr;
  std::size_t frames_ = 0;
  std::uint8_t read_width_ = 0;
  RxSlot* read_slot_ = nullptr;
  bool pop_tx_after_ = false;
  std::atomic<bool> tx_pop_pending_{false};  // written by the ISR, read by send()
  void settle_tx_pop() {
    if (tx_pop_pending_.load(std::memory_order_relaxed)) {
      tx_pop_pending_.store(false, std::memory_order_relaxed);
      tx_.commit_pop();
    }
  }
  bool ce_high_after_ = false;
  // The detached batch back to PRX ran (finish_tx): its R_RX_PL_WID is looked at by the next service()
  // (ISR), its counts added once (the ISR or counters() with the ISRs masked; hence mutable).
  bool back_to_rx_ = false;
  mutable bool counts_pending_ = false;
  void count_finish(const std::uint32_t* in) const;

  // One slot more than kTxQueue: the slot of the payload a detached batch is still writing to the chip,
  // freed at the sequencer's next entry (tx_pop_pending_).
  Queue<TxSlot, kTxQueue + 1> tx_;
  Queue<RxSlot, kRxQueue> rx_;
  RxSlot rx_scratch_;                                  // a payload read while rx_ is full
  std::array<std::uint32_t, kRxFrames> read_out_{};    // R_RX_PAYLOAD + NOPs, prefilled
  std::array<std::uint32_t, kMiscFrames> misc_out_{};  // every other batch
  std::array<std::uint32_t, kMiscFrames> misc_in_{};
  std::atomic<bool> on_air_{false};                  // written by the ISR, read by send()/timeout_due()
  std::atomic<std::uint32_t> tx_started_ms_{0};      // ditto
  std::atomic<std::uint32_t> sent_{0}, dropped_{0};  // main loop
  mutable std::atomic<std::uint32_t> retries_{0}, losses_{0};  // ISR (or settle_counts(), ISRs masked)
  std::atomic<std::uint32_t> rx_overflows_{0};                 // ISR
};

// --- The main loop's calls, inline (Nrf24Radio's send()/receive() compile them into themselves: no second
// call per payload or per tick).

namespace detail {
/// A TX slot's payload frames f[0..32) for the n (1..32) bytes at p; previous: the slot's last payload size
/// (0: none). Between uses the frames hold "more" (CONT, PCS0) in their upper bytes, except the last frame
/// of the previous payload and the second frame of the R_RX_PL_WID after it (written when the batch that
/// finished the payload before sent it, finish_tx): both "last" (CONT 0), they go back first (the
/// R_RX_PL_WID's first frame is a "more" frame already). Then each byte but the last is stored into TXDATA
/// [7:0] alone (byte 0 of the frame: little-endian), and the last frame is written whole (CSN rises after
/// it): about 2 cycles a byte.
inline void put_payload_frames(std::uint32_t* f, std::size_t previous, const std::uint8_t* p, std::size_t n) {
  static_assert(std::endian::native == std::endian::little, "TXDATA [7:0] is the frame's first byte");
  constexpr std::uint32_t kMore = spi_frame::kKeepSelected | spi_frame::kSelect;
  if (previous != 0) {
    f[previous - 1] = kMore;
    if (previous + 1 < hal::kRadioMaxPayload) f[previous + 1] = kMore;
  }
  auto* const txdata = reinterpret_cast<std::uint8_t*>(f);  // unsigned char: may alias the frames
#pragma GCC unroll 4
  for (std::size_t i = 0; i + 1 < n; ++i) txdata[4 * i] = p[i];
  f[n - 1] = spi_frame::last(p[n - 1]);
}

/// The n bytes the received frames f[0..n) carry, to out.
inline void take_payload_bytes(std::uint8_t* out, const std::uint32_t* f, std::size_t n) {
#pragma GCC unroll 4
  for (std::size_t i = 0; i < n; ++i) out[i] = spi_frame::byte_of(f[i]);
}

/// A counter with one writer (one context): a plain load and store, no read-modify-write loop.
inline void add_one(std::atomic<std::uint32_t>& counter) {
  counter.store(counter.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
}
}  // namespace detail

inline bool Nrf24Sequencer::send(std::span<const std::uint8_t> payload, bool& wake) {
  wake = false;
  // The flag before the size: an interrupt that frees the slot between the two makes `waiting` one short
  // at worst (a payload more is queued, which the fourth slot holds), never one too many (a refusal).
  const std::uint32_t on_its_way = tx_pop_pending_.load(std::memory_order_relaxed) ? 1u : 0u;
  std::atomic_signal_fence(std::memory_order_seq_cst);
  const std::uint32_t waiting = tx_.size() - on_its_way;
  if (!running_.load(std::memory_order_relaxed) || payload.empty() ||
      payload.size() > hal::kRadioMaxPayload || waiting >= kTxQueue) {
    detail::add_one(dropped_);
    return false;
  }
  TxSlot& slot = tx_.back();
  // W_TX_PAYLOAD's command frame is the constructor's (nothing else writes it).
  detail::put_payload_frames(slot.frames.data() + kTxPayloadAt + 1, slot.size, payload.data(),
                             payload.size());
  slot.size = static_cast<std::uint8_t>(payload.size());
  tx_.commit_push();
  detail::add_one(sent_);
  // After the push: an interrupt that finishes a transmission after this load sees the new slot.
  std::atomic_signal_fence(std::memory_order_seq_cst);
  wake = !on_air_.load(std::memory_order_relaxed);
  return true;
}

inline std::size_t Nrf24Sequencer::receive(std::span<std::uint8_t, hal::kRadioMaxPayload> out) {
  if (rx_.empty()) return 0;
  const RxSlot& slot = rx_.front();
  const std::size_t n = slot.size;
  detail::take_payload_bytes(out.data(), slot.frames.data() + 1, n);
  rx_.commit_pop();
  return n;
}

}  // namespace ts::firmware::k64f
