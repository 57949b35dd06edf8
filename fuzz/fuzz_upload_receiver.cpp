// fuzz_upload_receiver: the robot end of the trajectory upload (UploadReceiver), stateful.
//
// The input is a sequence of operations (FuzzedDataProvider) on one receiver: UploadBegin with fuzzed
// fields (a consistent hash or not), UploadChunk of the harness's current trajectory (right or wrong id,
// index in or out of range, sample intact or corrupted), bursts of chunks in fuzzed orders with losses and
// duplicates, raw payload bytes through UploadBegin/UploadChunk::decode, clear(), and a clean upload that
// must succeed. Invariants after every operation (docs/fuzzing.md):
//   - state() is one of the four enum values; samples().size() <= kMaxTrajectorySamples;
//   - holds(h) (for the receiver's hash, the harness's hash and a fuzzed one) implies state kComplete and
//     h == trajectory_hash(sample_time_ms(), samples()); kComplete implies holds(hash());
//   - every reply encodes and decodes back equal; an UploadResult kOk means the receiver holds its hash;
//   - a clean upload (new id, valid count and Ts, right hash, every chunk at least once in any order)
//     ends kComplete holding exactly the samples sent.

#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <new>
#include <numeric>
#include <optional>
#include <span>
#include <vector>

#include "fuzz_check.hpp"
#include "trackstation/link/upload.hpp"

namespace {

using namespace ts::link;

template <typename Msg>
void check_encodes(const Msg& m) {
  std::array<std::uint8_t, kMaxPayloadSize> buffer{};
  const auto n = m.encode(buffer);
  FUZZ_CHECK(n && *n == Msg::kPayloadSize);
  const auto back = Msg::decode(std::span<const std::uint8_t>(buffer).first(*n));
  FUZZ_CHECK(back && *back == m);
}

class Harness {
 public:
  // receiver: a freshly constructed one per input; samples: an empty vector (capacity kept between inputs).
  Harness(FuzzedDataProvider& in, UploadReceiver& receiver, std::vector<TrajectorySampleWire>& samples)
      : in_(in), receiver_(&receiver), samples_(samples) {
    samples_.clear();
  }

  void run() {
    check_state();
    while (in_.remaining_bytes() > 0) {
      switch (in_.ConsumeIntegralInRange<int>(0, 7)) {
        case 0:
          begin(/*clean=*/false);
          break;
        case 1:
        case 2:
          chunk();
          break;
        case 3:
          burst();
          break;
        case 4:
          raw();
          break;
        case 5:
          clear();
          break;
        case 6:
          clean_upload();
          break;
        default: {  // the Start check with an arbitrary hash
          const auto h = in_.ConsumeIntegral<std::uint32_t>();
          check_holds(h);
          break;
        }
      }
      check_state();
    }
  }

 private:
  // A new trajectory for the harness to upload; its samples come from a fuzzed seed (or raw bits).
  void make_trajectory(std::size_t count) {
    samples_.resize(count);
    std::uint32_t state = in_.ConsumeIntegral<std::uint32_t>() | 1u;
    const bool raw_bits = in_.ConsumeBool();  // NaN, inf and denormals too
    auto next = [&state] {
      state ^= state << 13;
      state ^= state >> 17;
      state ^= state << 5;
      return state;
    };
    for (std::size_t i = 0; i < count; ++i) {
      auto& s = samples_[i];
      if (raw_bits) {
        s = {std::bit_cast<float>(next()), std::bit_cast<float>(next()), std::bit_cast<float>(next()),
             std::bit_cast<float>(next()), std::bit_cast<float>(next())};
      } else {
        const float t = static_cast<float>(i) * 0.01f;
        s = {t, static_cast<float>(next() % 1000) * 1e-3f, t * 0.5f, 0.2f, static_cast<float>(next() % 7)};
      }
    }
  }

  std::uint8_t fresh_id() {
    return static_cast<std::uint8_t>(current_id_ + 1 + in_.ConsumeIntegral<std::uint8_t>() % 8);
  }

  void begin(bool clean) {
    UploadBegin b;
    std::size_t count = 0;
    if (clean) {
      b.upload_id = static_cast<std::uint8_t>(current_id_ + 1);  // never a repeat of the current Begin
      // Mostly small; 1 in 16 up to the capacity (a full-size upload costs over 10 ms here).
      const bool small = in_.ConsumeIntegral<std::uint8_t>() < 0xF0;
      count = small ? in_.ConsumeIntegralInRange<std::size_t>(1, 64)
                    : in_.ConsumeIntegralInRange<std::size_t>(1, kMaxTrajectorySamples);
      b.sample_time_ms = in_.ConsumeIntegralInRange<std::uint16_t>(1, 65535);
    } else {
      b.upload_id = in_.ConsumeBool() ? fresh_id() : in_.ConsumeIntegral<std::uint8_t>();
      switch (in_.ConsumeIntegralInRange<int>(0, 7)) {  // 0..64 | the capacity +-2 | 1..16
        case 0:
          count = in_.ConsumeIntegralInRange<std::size_t>(0, 64);
          break;
        case 1:
          count =
              in_.ConsumeIntegralInRange<std::size_t>(kMaxTrajectorySamples - 2, kMaxTrajectorySamples + 2);
          break;
        default:
          count = in_.ConsumeIntegralInRange<std::size_t>(1, 16);
          break;
      }
      b.sample_time_ms = in_.ConsumeIntegral<std::uint16_t>();
    }
    // Samples are generated (and hashed) within the per-input budget; a count the receiver must refuse
    // needs none.
    if (count > kMaxTrajectorySamples) {
      samples_.clear();
    } else {
      if (count > budget_) count = count % 64 + 1;
      budget_ -= std::min(budget_, count);
      make_trajectory(count);
    }
    b.sample_count = static_cast<std::uint16_t>(count);
    sample_time_ms_ = b.sample_time_ms;
    hash_ = trajectory_hash(sample_time_ms_, samples_);
    b.hash = (clean || in_.ConsumeBool()) ? hash_ : in_.ConsumeIntegral<std::uint32_t>();
    upload_id_ = b.upload_id;
    send(b);
  }

  // Each message's reply is checked at once (cheap checks); check_state() runs after every operation.
  void send(const UploadBegin& b) {
    dirty_ = true;
    const auto reply = receiver_->on_begin(b);
    // Accepted (or the same Begin again): this id is now the receiver's current upload.
    const bool refused = reply.result && (reply.result->outcome == UploadOutcome::kBadBegin ||
                                          reply.result->outcome == UploadOutcome::kTooLarge);
    if (!refused) current_id_ = b.upload_id;
    check_reply(reply);
  }
  void send(const UploadChunk& c) {
    if (budget_ > 0) --budget_;
    dirty_ = true;
    check_reply(receiver_->on_chunk(c));
  }
  void clear() {
    dirty_ = true;
    receiver_->clear();
    current_id_ = 0;
  }

  UploadChunk chunk_of(std::size_t index) const {
    UploadChunk c;
    c.upload_id = upload_id_;
    c.index = static_cast<std::uint16_t>(index);
    if (index < samples_.size()) c.sample = samples_[index];
    return c;
  }

  void chunk() {
    const auto index = in_.ConsumeIntegralInRange<std::size_t>(0, samples_.size() + 1);
    UploadChunk c = chunk_of(index);
    const auto how = in_.ConsumeIntegral<std::uint8_t>();
    if (how & 1) c.upload_id = in_.ConsumeIntegral<std::uint8_t>();
    if (how & 2) c.index = in_.ConsumeIntegral<std::uint16_t>();
    if (how & 4) {  // one bit of the sample flipped
      std::array<std::uint8_t, TrajectorySampleWire::kSize> bytes{};
      c.sample.encode(bytes);
      const auto bit = in_.ConsumeIntegralInRange<std::size_t>(0, bytes.size() * 8 - 1);
      bytes[bit / 8] = static_cast<std::uint8_t>(bytes[bit / 8] ^ (1u << (bit % 8)));
      c.sample = TrajectorySampleWire::decode(bytes);
    }
    send(c);
  }

  // Chunks of the current trajectory in a fuzzed order, some lost, some duplicated.
  void burst() {
    if (samples_.empty()) return;
    const auto order = fuzzed_order(samples_.size());
    const auto loss = in_.ConsumeIntegral<std::uint8_t>();  // each chunk lost with probability loss/256
    std::uint32_t lcg = in_.ConsumeIntegral<std::uint32_t>();
    for (const std::size_t i : order) {
      if (budget_ == 0) break;
      lcg = lcg * 1664525u + 1013904223u;
      if ((lcg >> 24) < loss) continue;
      send(chunk_of(i));
      if (((lcg >> 16) & 0xff) < 16) send(chunk_of(i));  // duplicate
    }
  }

  // A permutation of 0..n-1: forward, reverse, a coprime stride or fuzzed swaps.
  std::vector<std::size_t> fuzzed_order(std::size_t n) {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    switch (in_.ConsumeIntegralInRange<int>(0, 3)) {
      case 0:
        break;
      case 1:
        std::reverse(order.begin(), order.end());
        break;
      case 2: {
        std::size_t stride = in_.ConsumeIntegralInRange<std::size_t>(1, n);
        while (std::gcd(stride, n) != 1) ++stride;
        for (std::size_t k = 0; k < n; ++k) order[k] = (k * stride) % n;
        break;
      }
      default: {
        const auto swaps = in_.ConsumeIntegralInRange<std::size_t>(0, 32);
        for (std::size_t k = 0; k < swaps; ++k) {
          std::swap(order[in_.ConsumeIntegralInRange<std::size_t>(0, n - 1)],
                    order[in_.ConsumeIntegralInRange<std::size_t>(0, n - 1)]);
        }
        break;
      }
    }
    return order;
  }

  // Payload bytes as they would arrive in a frame, through the decoders.
  void raw() {
    const bool is_begin = in_.ConsumeBool();
    const auto bytes = in_.ConsumeBytes<std::uint8_t>(in_.ConsumeIntegralInRange<std::size_t>(0, 32));
    if (is_begin) {
      if (const auto b = UploadBegin::decode(bytes)) send(*b);
    } else {
      if (const auto c = UploadChunk::decode(bytes)) send(*c);
    }
  }

  // New id, valid parameters, the right hash, every chunk at least once: must end complete.
  void clean_upload() {
    begin(/*clean=*/true);
    const auto order = fuzzed_order(samples_.size());
    for (const std::size_t i : order) send(chunk_of(i));
    FUZZ_CHECK(receiver_->state() == UploadReceiverState::kComplete);
    FUZZ_CHECK(receiver_->holds(hash_));
    FUZZ_CHECK(receiver_->sample_time_ms() == sample_time_ms_);
    const auto held = receiver_->samples();
    FUZZ_CHECK(held.size() == samples_.size());
    // Bytewise (NaN samples compare unequal to themselves).
    for (std::size_t i = 0; i < held.size(); ++i) {
      std::array<std::uint8_t, TrajectorySampleWire::kSize> a{}, b{};
      held[i].encode(a);
      samples_[i].encode(b);
      FUZZ_CHECK(a == b);
    }
  }

  void check_reply(const UploadReceiver::Reply& reply) {
    if (reply.ack) {
      check_encodes(*reply.ack);
      FUZZ_CHECK(reply.ack->next_expected <= kMaxTrajectorySamples);
    }
    if (reply.result) {
      check_encodes(*reply.result);
      if (reply.result->outcome == UploadOutcome::kOk) {
        FUZZ_CHECK(receiver_->holds(reply.result->hash));
        FUZZ_CHECK(reply.result->sample_count == receiver_->samples().size());
      }
    }
    const auto state = receiver_->state();
    FUZZ_CHECK(static_cast<std::uint8_t>(state) <= static_cast<std::uint8_t>(UploadReceiverState::kRejected));
    FUZZ_CHECK(receiver_->samples().size() <= kMaxTrajectorySamples);
  }

  void check_holds(std::uint32_t h) {
    if (!receiver_->holds(h)) return;
    FUZZ_CHECK(receiver_->state() == UploadReceiverState::kComplete);
    // The held samples' hash, recomputed only when a message (or clear) may have changed them.
    if (dirty_) {
      held_hash_ = trajectory_hash(receiver_->sample_time_ms(), receiver_->samples());
      dirty_ = false;
    }
    FUZZ_CHECK(held_hash_ == h);
  }

  void check_state() {
    const auto state = receiver_->state();
    FUZZ_CHECK(state == UploadReceiverState::kEmpty || state == UploadReceiverState::kReceiving ||
               state == UploadReceiverState::kComplete || state == UploadReceiverState::kRejected);
    FUZZ_CHECK(receiver_->samples().size() <= kMaxTrajectorySamples);
    if (state == UploadReceiverState::kComplete) {
      FUZZ_CHECK(!receiver_->samples().empty());
      FUZZ_CHECK(receiver_->holds(receiver_->hash()));
    }
    check_holds(receiver_->hash());
    check_holds(hash_);
  }

  FuzzedDataProvider& in_;
  UploadReceiver* receiver_;
  std::vector<TrajectorySampleWire>& samples_;  // the harness's current trajectory
  std::uint16_t sample_time_ms_ = 0;
  std::uint32_t hash_ = 0;
  std::uint8_t upload_id_ = 0;
  bool dirty_ = true;
  std::uint32_t held_hash_ = 0;
  // Chunks sent plus samples generated per input, so one input's run time stays bounded (one full-size
  // upload fits); then bursts stop and new trajectories have at most 64 samples.
  std::size_t budget_ = kMaxTrajectorySamples + 512;
  std::uint8_t current_id_ = 0;  // the id of the receiver's current upload (as far as the harness knows)
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The receiver (about 86 KiB) lives in static storage, as in the firmware, but is constructed afresh
  // for every input; a heap allocation per input would cost a page fault per page under ASan's quarantine.
  alignas(UploadReceiver) static unsigned char storage[sizeof(UploadReceiver)];
  static std::vector<TrajectorySampleWire> samples;
  auto* receiver = new (storage) UploadReceiver();
  FuzzedDataProvider in(data, size);
  Harness(in, *receiver, samples).run();
  receiver->~UploadReceiver();
  return 0;
}
