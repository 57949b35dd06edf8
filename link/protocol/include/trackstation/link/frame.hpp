#pragma once
// Frames on the serial byte stream (docs/protocol.md, "Framing"):
//
//   raw frame   = header (5) | payload (0..kMaxPayloadSize) | CRC-32C(header|payload), little-endian (4)
//   on serial   = COBS(raw frame) | 0x00
//   on radio    = raw frame as one nRF24L01+ payload (<= 32 bytes; the radio delimits packets itself)
//
//   header:  +0 version u8 (=1) | +1 type u8 | +2 source u8 | +3 destination u8 | +4 sequence u8
//
// Threads: a Deframer is used by one thread at a time (the one reading the port). No heap, no exceptions.

#include <array>
#include <bitset>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "trackstation/link/cobs.hpp"

namespace ts::link {

/// Version 2: Hello carries the station id and the session address (ownership).
inline constexpr std::uint8_t kProtocolVersion = 2;
inline constexpr std::size_t kHeaderSize = 5;
inline constexpr std::size_t kCrcSize = 4;
inline constexpr std::size_t kMinFrameSize = kHeaderSize + kCrcSize;  // empty payload
/// nRF24L01+ maximum payload: every frame that crosses the radio fits one.
inline constexpr std::size_t kRadioPayloadSize = 32;
inline constexpr std::size_t kMaxRadioPayload = kRadioPayloadSize - kMinFrameSize;  // 23 bytes
/// Largest raw frame on the serial side (bridge-local messages, later upload chunks) and its payload.
inline constexpr std::size_t kMaxFrameSize = 128;
inline constexpr std::size_t kMaxPayloadSize = kMaxFrameSize - kMinFrameSize;
/// Largest COBS-encoded frame, delimiter excluded; with the delimiter it is kMaxWireFrameSize.
inline constexpr std::size_t kMaxEncodedFrameSize = cobs_max_encoded_size(kMaxFrameSize);
inline constexpr std::size_t kMaxWireFrameSize = kMaxEncodedFrameSize + 1;

/// Addresses: 0x00 station, 0x01 bridge, 0x10 + N robot N (N = 0..0xEE), 0xFF broadcast.
namespace address {
inline constexpr std::uint8_t kStation = 0x00;
inline constexpr std::uint8_t kBridge = 0x01;
/// Session addresses the robot assigns to the station that owns it (docs/protocol.md "Ownership").
inline constexpr std::uint8_t kSessionFirst = 0x02;
inline constexpr std::uint8_t kSessionLast = 0x0F;
inline constexpr std::uint8_t kRobotBase = 0x10;
inline constexpr std::uint8_t kBroadcast = 0xFF;
constexpr std::uint8_t robot(std::uint8_t n) {
  return static_cast<std::uint8_t>(kRobotBase + n);
}
}  // namespace address

enum class MessageType : std::uint8_t {
  kHello = 0x01,
  kHeartbeat = 0x02,
  kSetParameters = 0x10,
  kGetParameters = 0x11,
  kParameters = 0x12,
  kStart = 0x20,
  kStop = 0x21,
  kEmergencyStop = 0x22,
  kStatus = 0x30,
  kGetStatus = 0x31,
  kTelemetryPose = 0x40,
  kTelemetryControl = 0x41,
  kLinkStats = 0x50,
  kUploadBegin = 0x60,
  kUploadChunk = 0x61,
  kUploadAck = 0x62,
  kUploadResult = 0x63,
  kNonceOffer = 0x70,       ///< robot -> station (auth.hpp)
  kAuthRefused = 0x71,      ///< robot -> station (auth.hpp)
  kProvisionKey = 0x72,     ///< station -> robot, USB serial only (auth.hpp)
  kProvisionResult = 0x73,  ///< robot -> station, USB serial only (auth.hpp)
};

struct Header {
  std::uint8_t version = kProtocolVersion;
  MessageType type = MessageType::kHeartbeat;
  std::uint8_t source = address::kStation;
  std::uint8_t destination = address::kBroadcast;
  std::uint8_t sequence = 0;  ///< per sender, +1 per frame sent, wraps 255 -> 0
  friend bool operator==(const Header&, const Header&) = default;
};

/// Writes the raw frame (header | payload | CRC) into `out`. nullopt if it does not fit or the payload
/// exceeds kMaxPayloadSize.
std::optional<std::size_t> encode_raw_frame(const Header& header, std::span<const std::uint8_t> payload,
                                            std::span<std::uint8_t> out);

/// The same raw frame around a payload already in place: the caller wrote payload_size bytes at
/// out[kHeaderSize...] (e.g. a message's encode() into out.subspan(kHeaderSize)); this writes the header
/// in front and the CRC behind, copying nothing. nullopt if it does not fit or the payload exceeds
/// kMaxPayloadSize (out is then unchanged).
std::optional<std::size_t> seal_raw_frame(const Header& header, std::size_t payload_size,
                                          std::span<std::uint8_t> out);

/// Writes COBS(raw frame) followed by the 0x00 delimiter into `out`: the bytes to put on the serial line.
std::optional<std::size_t> encode_frame(const Header& header, std::span<const std::uint8_t> payload,
                                        std::span<std::uint8_t> out);

/// A checked frame. `payload` points into the deframer's buffer: valid only during the callback.
struct FrameView {
  Header header;  ///< header.type without kKeyedTypeFlag (auth.hpp)
  std::span<const std::uint8_t> payload;
  /// A keyed frame (its type byte had kKeyedTypeFlag; auth.hpp): it carries no CRC, so nothing about it
  /// is checked until verify_keyed_frame(). `counter` is the full 32-bit counter (header.sequence is its
  /// low byte) and `raw` the whole raw frame, tag included.
  bool keyed = false;
  std::uint32_t counter = 0;
  std::span<const std::uint8_t> raw;
};

/// Checks a raw frame (length, CRC, version) and splits it. Used by the deframer and by the radio side.
/// A type byte with kKeyedTypeFlag set makes it a keyed frame (auth.hpp): at least kMinKeyedFrameSize
/// bytes and the version are checked, there is no CRC; `raw` is set for every frame.
enum class RawFrameError : std::uint8_t { kNone, kTooShort, kCrc, kVersion };
struct RawFrameResult {
  RawFrameError error = RawFrameError::kNone;
  FrameView frame{};
};
RawFrameResult parse_raw_frame(std::span<const std::uint8_t> raw);

/// Link health of one receiving end, as plain data (UI shows it, logs keep it).
struct LinkCounters {
  std::uint64_t bytes = 0;          ///< every byte fed, delimiters included
  std::uint64_t good_frames = 0;    ///< delivered to the callback
  std::uint64_t crc_errors = 0;     ///< decoded but CRC mismatch
  std::uint64_t cobs_errors = 0;    ///< malformed COBS (bad code byte, truncated block)
  std::uint64_t oversized = 0;      ///< longer than kMaxEncodedFrameSize before a delimiter; skipped
  std::uint64_t too_short = 0;      ///< fewer than kMinFrameSize (keyed: kMinKeyedFrameSize) bytes decoded
  std::uint64_t bad_version = 0;    ///< CRC good (keyed: unchecked), protocol version not kProtocolVersion
  std::uint64_t sequence_gaps = 0;  ///< number of gaps seen in any source's sequence
  std::uint64_t lost_frames = 0;    ///< frames missing by those gaps (mod 256, wrap 255 -> 0)
  std::uint64_t duplicates = 0;     ///< same sequence as the previous frame of that source
  friend bool operator==(const LinkCounters&, const LinkCounters&) = default;
};

/// Per-source sequence tracking: the first frame from a source sets the reference; afterwards a
/// frame whose sequence is ahead of last+1 (mod 256) counts the skipped ones as lost.
class SequenceTracker {
 public:
  void observe(std::uint8_t source, std::uint8_t sequence, LinkCounters& counters);
  /// Forget a source (e.g. after it restarted and said Hello): its next frame sets a new reference.
  void reset(std::uint8_t source) { seen_.reset(source); }
  void reset_all() { seen_.reset(); }

 private:
  std::array<std::uint8_t, 256> last_{};
  std::bitset<256> seen_;
};

/// Turns an arbitrarily chunked byte stream into checked frames. Resynchronises at the next 0x00
/// after garbage, oversized or truncated input. Fixed capacity: kMaxEncodedFrameSize bytes.
class Deframer {
 public:
  /// Feeds bytes; calls on_frame(const FrameView&) for each good frame, in order, before returning.
  /// Works a run of bytes at a time (up to the next delimiter), not byte by byte.
  template <typename OnFrame>
  void feed(std::span<const std::uint8_t> bytes, OnFrame&& on_frame) {
    while (!bytes.empty()) {
      if (auto frame = take_run(bytes)) on_frame(static_cast<const FrameView&>(*frame));
    }
  }

  const LinkCounters& counters() const { return counters_; }
  /// The version byte of the last CRC frame counted in bad_version (its CRC was good, so the byte is what
  /// the sender wrote: the protocol it speaks); 0 before any. Keyed frames do not set it.
  std::uint8_t last_bad_version() const { return last_bad_version_; }
  SequenceTracker& sequences() { return sequences_; }
  /// Drops any partial frame (e.g. after the port reopened); counters are kept.
  void reset_partial() {
    length_ = 0;
    skipping_ = false;
  }
  /// Overwrites what the deframer still holds of frames it has finished (delivered or rejected): all of
  /// its decoded buffer, and its encoded buffer past the frame in progress. The frame in progress is kept,
  /// so its rest may come in a later feed(). For a port that carries secrets (the robot's bench port,
  /// ProvisionKey); call it between feed()s, not from the callback (the frame view points into the
  /// decoded buffer).
  void wipe_finished_frames();
  /// For tests only: the whole encoded buffer, including the bytes past the frame in progress, which
  /// nothing else reads.
  std::span<const std::uint8_t> encoded_buffer_for_tests() const { return encoded_; }

 private:
  /// Consumes `bytes` up to and including the first delimiter (all of them if none) and drops them
  /// from the front of `bytes`; returns the frame that delimiter completed, if good.
  std::optional<FrameView> take_run(std::span<const std::uint8_t>& bytes);
  std::optional<FrameView> finish();

  std::array<std::uint8_t, kMaxEncodedFrameSize> encoded_;  ///< only [0, length_) is read
  std::array<std::uint8_t, kMaxFrameSize> decoded_;         ///< only what cobs_decode wrote is read
  std::size_t length_ = 0;
  bool skipping_ = false;  ///< oversized: discard until the next delimiter
  std::uint8_t last_bad_version_ = 0;
  LinkCounters counters_;
  SequenceTracker sequences_;
};

}  // namespace ts::link
