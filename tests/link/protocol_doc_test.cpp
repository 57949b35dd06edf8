// The known answers and the worked example of docs/protocol.md, read from the document and checked against
// ts_link_protocol: the CRC-32C and COBS vectors, the upload example's sample encodings, its hash and every
// frame of it, both ways (the code's bytes equal the document's, and the document's frames decode to the
// messages). The document's path comes from CMake (TS_PROTOCOL_DOC).
#include "protocol_doc.hpp"
#include "trackstation/link/cobs.hpp"
#include "trackstation/link/crc32c.hpp"
#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/link/upload.hpp"

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

namespace ts::link {
namespace {

using Bytes = std::vector<std::uint8_t>;

const std::string kDoc = TS_PROTOCOL_DOC;

std::string hex(const Bytes& b) {
  static const char* digits = "0123456789ABCDEF";
  std::string s;
  for (const auto v : b) {
    if (!s.empty()) s += ' ';
    s += digits[v >> 4];
    s += digits[v & 15];
  }
  return s;
}

TEST(ProtocolDoc, CrcVectorsAreWhatCrc32cComputes) {
  const doc::Table table = doc::read_table(kDoc, "vectors:crc32c");
  ASSERT_EQ(table.header.size(), 2u) << table.where;
  EXPECT_GE(table.rows.size(), 6u) << table.where
                                   << ": the check value, empty input and the RFC 3720 vectors";
  bool check_value = false;
  for (const doc::Row& row : table.rows) {
    const std::string at = doc::where(kDoc, row);
    const Bytes input = doc::parse_bytes(row.cells[0], at);
    const std::uint32_t expected = doc::parse_hex_u32(row.cells[1], at);
    EXPECT_EQ(crc32c(input), expected) << at << ": CRC-32C of " << row.cells[0];
    if (input == Bytes{'1', '2', '3', '4', '5', '6', '7', '8', '9'}) check_value = expected == kCrc32cCheck;
  }
  EXPECT_TRUE(check_value) << table.where << ": the table lists the check value of \"123456789\"";
}

TEST(ProtocolDoc, CobsVectorsEncodeAndDecodeAsListed) {
  const doc::Table table = doc::read_table(kDoc, "vectors:cobs");
  ASSERT_EQ(table.header.size(), 3u) << table.where;
  std::vector<std::size_t> lengths;
  for (const doc::Row& row : table.rows) {
    const std::string at = doc::where(kDoc, row);
    const Bytes raw = doc::parse_bytes(row.cells[1], at);
    const Bytes encoded = doc::parse_bytes(row.cells[2], at);
    lengths.push_back(raw.size());

    Bytes out(cobs_max_encoded_size(raw.size()));
    const auto n = cobs_encode(raw, out);
    ASSERT_TRUE(n.has_value()) << at;
    out.resize(*n);
    EXPECT_EQ(hex(out), hex(encoded)) << at << ": encoding of " << row.cells[0];

    Bytes back(raw.size() + 1);
    const auto m = cobs_decode(encoded, back);
    ASSERT_TRUE(m.has_value()) << at << ": " << row.cells[0] << " does not decode";
    back.resize(*m);
    EXPECT_EQ(hex(back), hex(raw)) << at << ": decoding of " << row.cells[0];
  }
  // The cases a new implementation gets wrong: around the 254-byte block, with and without a 00 after it.
  for (const std::size_t length : {0u, 1u, 2u, 4u, 253u, 254u, 255u, 256u})
    EXPECT_NE(std::find(lengths.begin(), lengths.end(), length), lengths.end())
        << table.where << ": no vector of " << length << " raw bytes";
}

// The upload example: 3 samples, their Ts and count, the hash.
struct Example {
  std::uint16_t sample_time_ms = 0;
  std::vector<TrajectorySampleWire> samples;
  std::uint32_t hash = 0;
};

Example read_example() {
  Example ex;
  const doc::Table hash = doc::read_table(kDoc, "example:upload-hash");
  if (hash.rows.size() != 1 || hash.header.size() != 3)
    throw std::runtime_error(hash.where + ": expected one row of sample_time_ms, sample_count, hash");
  const std::string hash_at = doc::where(kDoc, hash.rows[0]);
  ex.sample_time_ms = static_cast<std::uint16_t>(doc::parse_integer(hash.rows[0].cells[0], hash_at));
  const long count = doc::parse_integer(hash.rows[0].cells[1], hash_at);
  ex.hash = doc::parse_hex_u32(hash.rows[0].cells[2], hash_at);

  const doc::Table samples = doc::read_table(kDoc, "example:upload-samples");
  if (samples.header.size() != 8) throw std::runtime_error(samples.where + ": expected 8 columns");
  for (const doc::Row& row : samples.rows) {
    const std::string at = doc::where(kDoc, row);
    const long k = doc::parse_integer(row.cells[0], at);
    if (k != static_cast<long>(ex.samples.size()))
      throw std::runtime_error(at + ": k is not the row's index");
    if (doc::parse_integer(row.cells[1], at) != k * ex.sample_time_ms)
      throw std::runtime_error(at + ": t [ms] is not k * Ts");
    ex.samples.push_back({doc::parse_float(row.cells[2], at), doc::parse_float(row.cells[3], at),
                          doc::parse_float(row.cells[4], at), doc::parse_float(row.cells[5], at),
                          doc::parse_float(row.cells[6], at)});
  }
  if (count != static_cast<long>(ex.samples.size()))
    throw std::runtime_error(hash_at + ": sample_count is not the number of sample rows");
  return ex;
}

TEST(ProtocolDoc, UploadExampleSamplesEncodeToTheirWireBytes) {
  const doc::Table table = doc::read_table(kDoc, "example:upload-samples");
  for (const doc::Row& row : table.rows) {
    const std::string at = doc::where(kDoc, row);
    const TrajectorySampleWire s{doc::parse_float(row.cells[2], at), doc::parse_float(row.cells[3], at),
                                 doc::parse_float(row.cells[4], at), doc::parse_float(row.cells[5], at),
                                 doc::parse_float(row.cells[6], at)};
    std::array<std::uint8_t, TrajectorySampleWire::kSize> wire{};
    s.encode(wire);
    const Bytes expected = doc::parse_bytes(row.cells[7], at);
    EXPECT_EQ(hex(Bytes(wire.begin(), wire.end())), hex(expected)) << at;
    ASSERT_EQ(expected.size(), TrajectorySampleWire::kSize) << at;
    std::array<std::uint8_t, TrajectorySampleWire::kSize> from_doc{};
    std::copy(expected.begin(), expected.end(), from_doc.begin());
    EXPECT_EQ(TrajectorySampleWire::decode(from_doc), s) << at << ": the bytes decode to the decimal values";
  }
}

TEST(ProtocolDoc, UploadExampleHashIsTheTrajectoryHash) {
  const Example ex = read_example();
  EXPECT_EQ(trajectory_hash(ex.sample_time_ms, ex.samples), ex.hash);
  // The same by the document's formula: CRC-32C over Ts, count (u16 LE) and the samples' encodings.
  Bytes bytes{static_cast<std::uint8_t>(ex.sample_time_ms), static_cast<std::uint8_t>(ex.sample_time_ms >> 8),
              static_cast<std::uint8_t>(ex.samples.size()),
              static_cast<std::uint8_t>(ex.samples.size() >> 8)};
  for (const auto& s : ex.samples) {
    std::array<std::uint8_t, TrajectorySampleWire::kSize> wire{};
    s.encode(wire);
    bytes.insert(bytes.end(), wire.begin(), wire.end());
  }
  EXPECT_EQ(crc32c(bytes), ex.hash);
}

struct ExpectedFrame {
  std::string name;
  Header header;
  Bytes payload;
};

template <typename Msg>
ExpectedFrame frame(std::string name, const Msg& msg, std::uint8_t source, std::uint8_t destination,
                    std::uint8_t sequence) {
  std::array<std::uint8_t, kMaxPayloadSize> payload{};
  const auto n = msg.encode(payload);
  EXPECT_TRUE(n.has_value()) << name;
  return {std::move(name), Header{kProtocolVersion, Msg::kType, source, destination, sequence},
          Bytes(payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(n.value_or(0)))};
}

// The scenario the document states: station at session address 0x02, robot 0 (0x10), upload_id 7, the
// station's sequence numbers from 5, the robot's from 0x20, nothing lost. The robot's frames are what its
// UploadReceiver answers.
std::vector<ExpectedFrame> example_frames(const Example& ex) {
  constexpr std::uint8_t kStation = 0x02, kRobot = address::robot(0), kUploadId = 7;
  std::uint8_t station_seq = 5, robot_seq = 0x20;
  std::vector<ExpectedFrame> frames;
  UploadReceiver receiver;
  const auto robot_replies = [&](const UploadReceiver::Reply& reply, const std::string& to) {
    if (reply.ack) frames.push_back(frame("UploadAck to " + to, *reply.ack, kRobot, kStation, robot_seq++));
    if (reply.result) frames.push_back(frame("UploadResult", *reply.result, kRobot, kStation, robot_seq++));
  };
  const UploadBegin begin{kUploadId, static_cast<std::uint16_t>(ex.samples.size()), ex.sample_time_ms,
                          ex.hash};
  frames.push_back(frame("UploadBegin", begin, kStation, kRobot, station_seq++));
  robot_replies(receiver.on_begin(begin), "the Begin");
  for (std::size_t k = 0; k < ex.samples.size(); ++k) {
    const UploadChunk chunk{kUploadId, static_cast<std::uint16_t>(k), ex.samples[k]};
    frames.push_back(frame("UploadChunk " + std::to_string(k), chunk, kStation, kRobot, station_seq++));
    robot_replies(receiver.on_chunk(chunk), "chunk " + std::to_string(k));
  }
  EXPECT_TRUE(receiver.holds(ex.hash));
  frames.push_back(frame("StartRun", StartRun{ex.hash, 0.0f, 0.0f, 0.0f}, kStation, kRobot, station_seq++));
  return frames;
}

TEST(ProtocolDoc, UploadExampleFramesAreWhatTheCodeSends) {
  const Example ex = read_example();
  const std::vector<ExpectedFrame> expected = example_frames(ex);
  const doc::Table table = doc::read_table(kDoc, "example:upload-frames");
  ASSERT_EQ(table.header.size(), 3u) << table.where;
  ASSERT_EQ(table.rows.size(), expected.size()) << table.where << ": one row per frame of the exchange";
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const doc::Row& row = table.rows[i];
    const ExpectedFrame& e = expected[i];
    const std::string at = doc::where(kDoc, row);
    EXPECT_EQ(row.cells[0], e.name) << at;

    std::array<std::uint8_t, kMaxFrameSize> raw{};
    const auto n = encode_raw_frame(e.header, e.payload, raw);
    ASSERT_TRUE(n.has_value()) << at;
    const Bytes doc_raw = doc::parse_bytes(row.cells[1], at);
    EXPECT_EQ(hex(Bytes(raw.begin(), raw.begin() + static_cast<std::ptrdiff_t>(*n))), hex(doc_raw))
        << at << ": raw frame of " << e.name;
    EXPECT_LE(doc_raw.size(), kRadioPayloadSize) << at << ": crosses the radio as one payload";

    std::array<std::uint8_t, kMaxWireFrameSize> wire{};
    const auto m = encode_frame(e.header, e.payload, wire);
    ASSERT_TRUE(m.has_value()) << at;
    const Bytes doc_wire = doc::parse_bytes(row.cells[2], at);
    EXPECT_EQ(hex(Bytes(wire.begin(), wire.begin() + static_cast<std::ptrdiff_t>(*m))), hex(doc_wire))
        << at << ": serial bytes of " << e.name;

    // The other way: the document's serial bytes deframe to its raw frame's header and payload.
    Deframer deframer;
    int delivered = 0;
    deframer.feed(doc_wire, [&](const FrameView& f) {
      ++delivered;
      EXPECT_EQ(f.header, e.header) << at;
      EXPECT_EQ(hex(Bytes(f.payload.begin(), f.payload.end())), hex(e.payload)) << at;
    });
    EXPECT_EQ(delivered, 1) << at << ": the serial bytes are one good frame";
  }
}

}  // namespace
}  // namespace ts::link
