// Deframer: resynchronisation, error counters, single-bit-flip rejection, sequence gaps, the wipe of
// finished frames.
#include "trackstation/link/frame.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "trackstation/link/messages.hpp"

namespace ts::link {
namespace {

using Bytes = std::vector<std::uint8_t>;

struct Received {
  Header header;
  Bytes payload;
};

Bytes frame_of(const Header& h, const Bytes& payload) {
  Bytes out(kMaxWireFrameSize);
  const auto n = encode_frame(h, payload, out);
  EXPECT_TRUE(n.has_value());
  out.resize(n.value_or(0));
  return out;
}

Bytes heartbeat_frame(std::uint8_t source, std::uint8_t seq, std::uint32_t uptime_ms = 1234) {
  Bytes out(kMaxWireFrameSize);
  const auto n = encode_message(Heartbeat{uptime_ms, 7}, source, address::kStation, seq, out);
  EXPECT_TRUE(n.has_value());
  out.resize(n.value_or(0));
  return out;
}

std::vector<Received> feed(Deframer& d, const Bytes& bytes) {
  std::vector<Received> got;
  d.feed(bytes, [&](const FrameView& f) {
    got.push_back({f.header, Bytes(f.payload.begin(), f.payload.end())});
  });
  return got;
}

TEST(Frame, EncodesHeaderPayloadCrcThenDelimiter) {
  const Header h{kProtocolVersion, MessageType::kStatus, address::robot(2), address::kStation, 200};
  const Bytes payload{0x02, 0x00, 0x00};
  std::array<std::uint8_t, kMaxFrameSize> raw{};
  const auto n = encode_raw_frame(h, payload, raw);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(*n, kMinFrameSize + 3);
  EXPECT_EQ(raw[0], 2);  // the protocol version
  EXPECT_EQ(raw[1], 0x30);
  EXPECT_EQ(raw[2], 0x12);
  EXPECT_EQ(raw[3], 0x00);
  EXPECT_EQ(raw[4], 200);
  const Bytes wire = frame_of(h, payload);
  EXPECT_EQ(wire.back(), 0x00);
  for (std::size_t i = 0; i + 1 < wire.size(); ++i) EXPECT_NE(wire[i], 0x00);
}

// The robot encodes its payloads in place and seals the frame around them: the same bytes as
// encode_raw_frame; too large a payload or too small an output is refused and writes nothing.
TEST(Frame, SealAroundAPayloadInPlaceEqualsEncodeRawFrame) {
  const Header h{kProtocolVersion, MessageType::kTelemetryPose, address::robot(0), address::kStation, 77};
  const Bytes payload{0x10, 0x00, 0xFF, 0x01, 0x80, 0x00, 0x7F};
  std::array<std::uint8_t, kMaxFrameSize> copied{};
  const auto n = encode_raw_frame(h, payload, copied);
  ASSERT_TRUE(n.has_value());
  std::array<std::uint8_t, kMaxFrameSize> sealed{};
  std::copy(payload.begin(), payload.end(), sealed.begin() + kHeaderSize);
  const auto m = seal_raw_frame(h, payload.size(), sealed);
  ASSERT_EQ(m, n);
  EXPECT_TRUE(std::equal(copied.begin(), copied.begin() + static_cast<std::ptrdiff_t>(*n), sealed.begin()));
  const auto parsed = parse_raw_frame(std::span<const std::uint8_t>(sealed).first(*m));
  ASSERT_EQ(parsed.error, RawFrameError::kNone);
  EXPECT_EQ(parsed.frame.header, h);

  std::array<std::uint8_t, kMinFrameSize + 6> too_small{};
  EXPECT_FALSE(seal_raw_frame(h, payload.size(), too_small).has_value());
  EXPECT_TRUE(std::all_of(too_small.begin(), too_small.end(), [](std::uint8_t b) { return b == 0; }));
  std::array<std::uint8_t, kMaxFrameSize + 1> big{};
  EXPECT_FALSE(seal_raw_frame(h, kMaxPayloadSize + 1, big).has_value());
  EXPECT_TRUE(seal_raw_frame(h, kMaxPayloadSize, big).has_value());
}

TEST(Frame, PayloadTooLargeIsRejected) {
  const Bytes payload(kMaxPayloadSize + 1, 0xAB);
  Bytes out(1024);
  EXPECT_FALSE(encode_frame(Header{}, payload, out).has_value());
  const Bytes max_payload(kMaxPayloadSize, 0xAB);
  EXPECT_TRUE(encode_frame(Header{}, max_payload, out).has_value());
}

TEST(Deframer, DeliversFramesFedByteByByte) {
  Deframer d;
  const Bytes wire = heartbeat_frame(address::robot(0), 5);
  std::vector<Received> got;
  for (const auto b : wire) {
    const auto r = feed(d, Bytes{b});
    got.insert(got.end(), r.begin(), r.end());
  }
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].header.type, MessageType::kHeartbeat);
  EXPECT_EQ(got[0].header.source, address::robot(0));
  EXPECT_EQ(got[0].header.sequence, 5);
  EXPECT_EQ(d.counters().good_frames, 1u);
  EXPECT_EQ(d.counters().bytes, wire.size());
}

TEST(Deframer, IdleDelimitersAreIgnored) {
  Deframer d;
  Bytes wire{0x00, 0x00};
  const Bytes f = heartbeat_frame(address::kBridge, 1);
  wire.insert(wire.end(), f.begin(), f.end());
  wire.push_back(0x00);
  EXPECT_EQ(feed(d, wire).size(), 1u);
  EXPECT_EQ(d.counters().good_frames, 1u);
  EXPECT_EQ(d.counters().too_short + d.counters().cobs_errors + d.counters().crc_errors, 0u);
}

TEST(Deframer, GarbageThenGoodFrameResynchronises) {
  Deframer d;
  Bytes wire{0x13, 0x37, 0xC0, 0xFF, 0xEE, 0x42, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x00};
  const Bytes f = heartbeat_frame(address::kBridge, 9);
  wire.insert(wire.end(), f.begin(), f.end());
  const auto got = feed(d, wire);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].header.sequence, 9);
  EXPECT_EQ(d.counters().cobs_errors + d.counters().crc_errors + d.counters().too_short, 1u);
}

TEST(Deframer, TruncatedFrameResynchronises) {
  Deframer d;
  const Bytes f = heartbeat_frame(address::kBridge, 1);
  for (std::size_t cut = 1; cut + 1 < f.size(); ++cut) {
    Bytes wire(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(cut));
    wire.push_back(0x00);  // the sender died mid-frame; the line delimits
    const Bytes next = heartbeat_frame(address::kBridge, static_cast<std::uint8_t>(cut));
    wire.insert(wire.end(), next.begin(), next.end());
    const auto got = feed(d, wire);
    ASSERT_EQ(got.size(), 1u) << cut;
    EXPECT_EQ(got[0].header.sequence, static_cast<std::uint8_t>(cut));
  }
  const auto& c = d.counters();
  EXPECT_EQ(c.cobs_errors + c.too_short + c.crc_errors, f.size() - 2);
}

TEST(Deframer, TooShortFrameIsCounted) {
  Deframer d;
  const Bytes raw{0x01, 0x02, 0x03};
  Bytes enc(8);
  const auto n = cobs_encode(raw, enc);
  ASSERT_TRUE(n.has_value());
  enc.resize(*n);
  enc.push_back(0x00);
  EXPECT_TRUE(feed(d, enc).empty());
  EXPECT_EQ(d.counters().too_short, 1u);
}

TEST(Deframer, OversizedInputIsSkippedToTheNextDelimiter) {
  Deframer d;
  Bytes wire(kMaxEncodedFrameSize * 3, 0x5A);  // no delimiter for far too long
  wire.push_back(0x00);
  const Bytes f = heartbeat_frame(address::kBridge, 3);
  wire.insert(wire.end(), f.begin(), f.end());
  const auto got = feed(d, wire);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].header.sequence, 3);
  EXPECT_EQ(d.counters().oversized, 1u);
  EXPECT_EQ(d.counters().cobs_errors + d.counters().crc_errors, 0u);
}

TEST(Deframer, LargestFrameFitsTheBuffer) {
  Deframer d;
  const Bytes payload(kMaxPayloadSize, 0x77);
  const auto got = feed(d, frame_of(Header{}, payload));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].payload, payload);
  EXPECT_EQ(d.counters().oversized, 0u);
}

/// The raw frames (header | payload | CRC) `d` delivers for `bytes`.
std::vector<Bytes> feed_raw(Deframer& d, std::span<const std::uint8_t> bytes) {
  std::vector<Bytes> got;
  d.feed(bytes, [&](const FrameView& f) { got.emplace_back(f.raw.begin(), f.raw.end()); });
  return got;
}

Bytes raw_of(const Header& h, const Bytes& payload) {
  Bytes out(kMaxFrameSize);
  const auto n = encode_raw_frame(h, payload, out);
  EXPECT_TRUE(n.has_value());
  out.resize(n.value_or(0));
  return out;
}

bool all_zero(std::span<const std::uint8_t> bytes) {
  return std::all_of(bytes.begin(), bytes.end(), [](std::uint8_t b) { return b == 0; });
}

// The largest frame fills both buffers; after it, half of a short frame is in progress. The wipe
// overwrites the decoded frame (seen through the view the callback got, which points into the
// deframer) and the encoded bytes past the frame in progress, and keeps those of the frame in progress.
TEST(Deframer, WipeOverwritesFinishedFramesAndKeepsTheFrameInProgress) {
  Deframer d;
  Bytes payload(kMaxPayloadSize);
  for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<std::uint8_t>(i + 1);
  const Header big{kProtocolVersion, MessageType::kProvisionKey, address::kStation, address::robot(0), 3};
  const Bytes big_wire = frame_of(big, payload);
  ASSERT_EQ(big_wire.size(), kMaxWireFrameSize);
  std::span<const std::uint8_t> delivered;
  d.feed(big_wire, [&](const FrameView& f) { delivered = f.raw; });
  ASSERT_EQ(delivered.size(), kMaxFrameSize);
  const Bytes big_raw = raw_of(big, payload);
  ASSERT_TRUE(std::equal(delivered.begin(), delivered.end(), big_raw.begin()));

  const Bytes next = heartbeat_frame(address::kStation, 4);
  const std::size_t half = next.size() / 2;
  EXPECT_TRUE(feed_raw(d, std::span<const std::uint8_t>(next).first(half)).empty());
  const auto encoded = d.encoded_buffer_for_tests();
  ASSERT_EQ(encoded.size(), kMaxEncodedFrameSize);
  // Before the wipe the big frame's encoded bytes are still there past the half frame.
  ASSERT_TRUE(std::equal(encoded.begin() + static_cast<std::ptrdiff_t>(half), encoded.end(),
                         big_wire.begin() + static_cast<std::ptrdiff_t>(half)));

  d.wipe_finished_frames();
  EXPECT_TRUE(all_zero(delivered)) << "the decoded buffer still holds the delivered frame";
  EXPECT_TRUE(std::equal(encoded.begin(), encoded.begin() + static_cast<std::ptrdiff_t>(half), next.begin()));
  EXPECT_TRUE(all_zero(encoded.subspan(half))) << "the encoded buffer still holds the delivered frame";
  EXPECT_EQ(d.counters().good_frames, 1u);
}

// A frame split across two feeds, wiped between them, is delivered byte for byte; so are later frames.
TEST(Deframer, AFrameSplitAcrossTheWipeIsDeliveredIntact) {
  Deframer d;
  const Header h{kProtocolVersion, MessageType::kProvisionKey, address::kStation, address::robot(0), 9};
  Bytes key(32);
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(0xA0 + i);
  const Bytes first = frame_of(h, key);
  const Bytes second = heartbeat_frame(address::kStation, 10);
  Bytes stream = first;
  stream.insert(stream.end(), second.begin(), second.end() - 7);  // the second frame's first part
  const auto before = feed_raw(d, stream);
  ASSERT_EQ(before.size(), 1u);
  EXPECT_EQ(before[0], raw_of(h, key));

  d.wipe_finished_frames();
  const auto split = feed_raw(d, std::span<const std::uint8_t>(second).last(7));
  ASSERT_EQ(split.size(), 1u);
  Bytes heartbeat(Heartbeat::kPayloadSize);
  ASSERT_TRUE((Heartbeat{1234, 7}.encode(heartbeat).has_value()));
  EXPECT_EQ(split[0], raw_of(Header{kProtocolVersion, MessageType::kHeartbeat, address::kStation,
                                    address::kStation, 10},
                             heartbeat));
  d.wipe_finished_frames();
  const auto after = feed_raw(d, heartbeat_frame(address::kStation, 11));
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0][4], 11);
  EXPECT_EQ(d.counters().good_frames, 3u);
  EXPECT_EQ(d.counters().crc_errors + d.counters().cobs_errors + d.counters().too_short, 0u);
}

TEST(Deframer, WrongVersionIsCountedNotDelivered) {
  Deframer d;
  Header h;
  h.version = 1;  // a version 1 peer
  EXPECT_EQ(d.last_bad_version(), 0u);
  EXPECT_TRUE(feed(d, frame_of(h, {0x01})).empty());
  EXPECT_EQ(d.counters().bad_version, 1u);
  EXPECT_EQ(d.last_bad_version(), 1u);  // the protocol the sender speaks, for the station to name
  h.version = 7;
  EXPECT_TRUE(feed(d, frame_of(h, {0x01})).empty());
  EXPECT_EQ(d.last_bad_version(), 7u);
  EXPECT_EQ(feed(d, frame_of(Header{}, {0x01})).size(), 1u);
  EXPECT_EQ(d.last_bad_version(), 7u);  // a good frame does not clear it
}

// Every single-bit flip of an encoded frame (delimiter included) must not be delivered as a CRC frame;
// the next good frame after it must be. A flip that sets the type byte's kKeyedTypeFlag (0x80) turns a
// frame of at least 16 bytes into a keyed frame, which the deframer delivers unchecked (auth.hpp): it
// carries no CRC, and its tag, checked by verify_keyed_frame, fails.
void expect_every_bit_flip_rejected(const Bytes& wire) {
  const Bytes next = heartbeat_frame(address::kBridge, 77);
  for (std::size_t i = 0; i < wire.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      Deframer d;
      Bytes bad = wire;
      bad[i] = static_cast<std::uint8_t>(bad[i] ^ (1u << bit));
      bad.push_back(0x00);  // in case the flip hit the delimiter
      std::uint64_t keyed = 0;
      d.feed(bad, [&](const FrameView& f) {
        EXPECT_TRUE(f.keyed) << "byte " << i << " bit " << bit << " delivered as a CRC frame";
        keyed += f.keyed ? 1 : 0;
      });
      const auto got = feed(d, next);
      ASSERT_EQ(got.size(), 1u) << "byte " << i << " bit " << bit;
      EXPECT_EQ(got[0].header.sequence, 77);
      EXPECT_EQ(d.counters().good_frames, 1u + keyed);
    }
  }
}

TEST(Deframer, EverySingleBitFlipIsRejected) {
  Bytes out(kMaxWireFrameSize);
  Hello hello{1, 0, 3, 1, capability::kTelemetry | capability::kTrajectoryUpload, 2};
  auto n = encode_message(hello, address::robot(2), address::kStation, 10, out);
  ASSERT_TRUE(n.has_value());
  expect_every_bit_flip_rejected(Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(*n)));

  TelemetryPose pose{123456, 1500, -2500, 1571, 1510, -2490, 1570, telemetry_flag::kRunning};
  n = encode_message(pose, address::robot(2), address::kStation, 11, out);
  ASSERT_TRUE(n.has_value());
  expect_every_bit_flip_rejected(Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(*n)));

  n = encode_message(Stop{}, address::kStation, address::robot(2), 0, out);
  ASSERT_TRUE(n.has_value());
  expect_every_bit_flip_rejected(Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(*n)));

  Status status{RobotState::kFault, fault::kHeartbeatTimeout};  // payload with zero bytes in it
  n = encode_message(status, address::robot(2), address::kStation, 0, out);
  ASSERT_TRUE(n.has_value());
  expect_every_bit_flip_rejected(Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(*n)));
}

TEST(SequenceGaps, ConsecutiveFramesHaveNoGap) {
  Deframer d;
  for (int s = 0; s < 300; ++s) feed(d, heartbeat_frame(address::robot(1), static_cast<std::uint8_t>(s)));
  EXPECT_EQ(d.counters().good_frames, 300u);
  EXPECT_EQ(d.counters().sequence_gaps, 0u);
  EXPECT_EQ(d.counters().lost_frames, 0u);
}

TEST(SequenceGaps, WrapFrom255To0IsNotAGap) {
  Deframer d;
  feed(d, heartbeat_frame(address::robot(1), 254));
  feed(d, heartbeat_frame(address::robot(1), 255));
  feed(d, heartbeat_frame(address::robot(1), 0));
  feed(d, heartbeat_frame(address::robot(1), 1));
  EXPECT_EQ(d.counters().sequence_gaps, 0u);
  EXPECT_EQ(d.counters().lost_frames, 0u);
}

TEST(SequenceGaps, GapAcrossTheWrapCountsLostFrames) {
  Deframer d;
  feed(d, heartbeat_frame(address::robot(1), 253));
  feed(d, heartbeat_frame(address::robot(1), 2));  // 254 255 0 1 lost
  EXPECT_EQ(d.counters().sequence_gaps, 1u);
  EXPECT_EQ(d.counters().lost_frames, 4u);
  feed(d, heartbeat_frame(address::robot(1), 4));  // 3 lost
  EXPECT_EQ(d.counters().sequence_gaps, 2u);
  EXPECT_EQ(d.counters().lost_frames, 5u);
  feed(d, heartbeat_frame(address::robot(1), 4));  // duplicate
  EXPECT_EQ(d.counters().duplicates, 1u);
  EXPECT_EQ(d.counters().lost_frames, 5u);
}

TEST(SequenceGaps, TrackedPerSource) {
  Deframer d;
  feed(d, heartbeat_frame(address::robot(1), 10));
  feed(d, heartbeat_frame(address::kBridge, 200));
  feed(d, heartbeat_frame(address::robot(1), 11));
  feed(d, heartbeat_frame(address::kBridge, 201));
  EXPECT_EQ(d.counters().lost_frames, 0u);
  d.sequences().reset(address::robot(1));  // robot restarted: new reference
  feed(d, heartbeat_frame(address::robot(1), 0));
  EXPECT_EQ(d.counters().lost_frames, 0u);
}

TEST(SequenceGaps, CorruptedFramesShowUpAsLoss) {
  Deframer d;
  feed(d, heartbeat_frame(address::robot(1), 0));
  Bytes bad = heartbeat_frame(address::robot(1), 1);
  bad[3] ^= 0x10;
  feed(d, bad);
  feed(d, heartbeat_frame(address::robot(1), 2));
  EXPECT_EQ(d.counters().good_frames, 2u);
  EXPECT_EQ(d.counters().lost_frames, 1u);
}

}  // namespace
}  // namespace ts::link
