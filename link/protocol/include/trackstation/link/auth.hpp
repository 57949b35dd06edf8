#pragma once
// Authenticated ("keyed") frames, session nonces, the keyed trajectory digest and the key file
// (docs/protocol.md, "Authentication"). Portable like the rest of the protocol code: no heap, no
// exceptions; the robot firmware compiles the same source.
//
//   keyed raw frame = header (5) | counter bits 8..31, LE (3) | payload (0..16 on the radio) | tag (8)
//     header.type     = message type | kKeyedTypeFlag (0x80)
//     header.sequence = counter bits 0..7
//     tag             = first 8 bytes of HMAC-SHA-256(K_frame, nonce (u64 LE) | header | counter | payload)
//   The tag takes the CRC-32C's place: a keyed frame carries no CRC (the MAC detects corruption too).
//
// Keys: a robot's key K (kKeySize bytes in the key file) is never used directly. HKDF-SHA-256
// (RFC 5869; salt empty) derives three keys from it, each under its own info string:
//   K_frame  = HKDF(K, "trackstation v2 frame mac", 32)         the frame tags
//   K_digest = HKDF(K, "trackstation v2 trajectory digest", 32) the keyed trajectory digest
//   check    = HKDF(K, "trackstation v2 key check", 4)          identifies a key without revealing it
//
// Thread: each object is used by one thread. Secrets are wiped by wipe() / the destructors.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/link/sha256.hpp"
#include "trackstation/link/upload_messages.hpp"

namespace ts::link {

inline constexpr std::uint8_t kKeyedTypeFlag = 0x80;
inline constexpr std::size_t kCounterExtensionSize = 3;
inline constexpr std::size_t kTagSize = 8;
/// Header, counter extension and tag: a keyed frame's bytes besides its payload.
inline constexpr std::size_t kKeyedOverhead = kHeaderSize + kCounterExtensionSize + kTagSize;  // 16
inline constexpr std::size_t kMinKeyedFrameSize = kKeyedOverhead;
/// The largest payload of a keyed frame that crosses the radio (32 - 16).
inline constexpr std::size_t kMaxKeyedRadioPayload = kRadioPayloadSize - kKeyedOverhead;  // 16

/// The most tags a robot checks in one 1 ms tick; further keyed frames that tick are dropped unchecked
/// and counted, so a flood of bogus frames costs at most this many MACs a tick.
inline constexpr int kMaxVerificationsPerTick = 2;
/// The most samples a robot folds into the keyed trajectory digest in one tick.
inline constexpr int kDigestSamplesPerTick = 16;

/// A robot's key: 256 bits (the least accepted anywhere is 128).
inline constexpr std::size_t kKeySize = 32;
using LinkKey = std::array<std::uint8_t, kKeySize>;
using Tag = std::array<std::uint8_t, kTagSize>;

/// The keys derived from a robot's key (see the header comment), HMAC states precomputed.
class KeySchedule {
 public:
  explicit KeySchedule(const LinkKey& key);
  KeySchedule(const KeySchedule&) = default;
  KeySchedule& operator=(const KeySchedule&) = default;
  ~KeySchedule() { wipe(); }

  const HmacSha256Key& frame_key() const { return frame_; }
  const HmacSha256Key& digest_key() const { return digest_; }
  /// HKDF(K, "trackstation v2 key check", 4) as u32 LE: shown and compared to tell keys apart.
  std::uint32_t check_value() const { return check_; }
  void wipe();

 private:
  HmacSha256Key frame_;
  HmacSha256Key digest_;
  std::uint32_t check_ = 0;
};

/// Writes a keyed raw frame around a payload already in place at out[kHeaderSize + kCounterExtensionSize]:
/// header (type | kKeyedTypeFlag, sequence = counter & 0xFF; header.type and header.sequence as given are
/// replaced), the counter's upper 24 bits, and the tag behind the payload. nullopt if it does not fit or
/// the payload exceeds kMaxPayloadSize - (kCounterExtensionSize + kTagSize - kCrcSize).
std::optional<std::size_t> seal_keyed_frame(const Header& header, std::uint32_t counter, std::uint64_t nonce,
                                            std::size_t payload_size, const KeySchedule& keys,
                                            std::span<std::uint8_t> out);

/// The same, copying `payload` into place first.
std::optional<std::size_t> encode_keyed_raw_frame(const Header& header, std::uint32_t counter,
                                                  std::uint64_t nonce, std::span<const std::uint8_t> payload,
                                                  const KeySchedule& keys, std::span<std::uint8_t> out);

/// COBS(keyed raw frame) | 0x00: the bytes to put on the serial line.
std::optional<std::size_t> encode_keyed_frame(const Header& header, std::uint32_t counter,
                                              std::uint64_t nonce, std::span<const std::uint8_t> payload,
                                              const KeySchedule& keys, std::span<std::uint8_t> out);

/// The tag of a keyed frame: over nonce | raw frame without its last kTagSize bytes.
Tag keyed_frame_tag(std::span<const std::uint8_t> raw_without_tag, std::uint64_t nonce,
                    const KeySchedule& keys);

/// Checks a keyed frame (parse_raw_frame set frame.keyed) under `nonce`: recomputes the tag over
/// frame.raw and compares it in constant time. False for a frame that is not keyed.
bool verify_keyed_frame(const FrameView& frame, std::uint64_t nonce, const KeySchedule& keys);

/// Encodes `msg` as a keyed serial frame (COBS + delimiter).
template <typename Msg>
std::optional<std::size_t> encode_keyed_message(const Msg& msg, std::uint8_t source, std::uint8_t destination,
                                                std::uint32_t counter, std::uint64_t nonce,
                                                const KeySchedule& keys, std::span<std::uint8_t> out) {
  std::array<std::uint8_t, kMaxPayloadSize> payload{};
  const auto n = msg.encode(payload);
  if (!n) return std::nullopt;
  const Header header{kProtocolVersion, Msg::kType, source, destination, 0};
  return encode_keyed_frame(header, counter, nonce, std::span<const std::uint8_t>(payload).first(*n), keys,
                            out);
}

template <typename Msg>
constexpr std::size_t keyed_frame_size() {
  return kKeyedOverhead + Msg::kPayloadSize;
}

// ---------------------------------------------------------------------------------------------
// Messages of the authenticated link (byte layouts in docs/protocol.md, "Authentication").

/// Robot -> station, in answer to an unkeyed Hello when the robot holds a key: a fresh nonce from
/// its random source, held in the robot's pending slot until an authenticated claim takes it.
struct NonceOffer {
  static constexpr MessageType kType = MessageType::kNonceOffer;
  static constexpr std::size_t kPayloadSize = 16;
  std::uint32_t station_id = 0;  ///< +0 u32, the station_id of the Hello answered
  std::uint64_t nonce = 0;       ///< +4 u64, non-zero
  std::uint32_t boot_id = 0;     ///< +12 u32, the robot's boot id (as in its Hello)
  std::optional<std::size_t> encode(std::span<std::uint8_t> out) const;
  static std::optional<NonceOffer> decode(std::span<const std::uint8_t> in);
  friend bool operator==(const NonceOffer&, const NonceOffer&) = default;
};

/// Station -> robot, keyed Hello (type kHello | kKeyedTypeFlag): claims the robot under the offered
/// nonce (the frame is tagged under it). The robot answers with its Hello, as to an unkeyed Hello today.
struct SessionClaim {
  static constexpr MessageType kType = MessageType::kHello;
  static constexpr std::size_t kPayloadSize = 12;
  std::uint32_t station_id = 0;  ///< +0 u32, non-zero
  std::uint64_t nonce = 0;  ///< +4 u64, the NonceOffer's nonce (so a stale offer is told from a wrong key)
  std::optional<std::size_t> encode(std::span<std::uint8_t> out) const;
  static std::optional<SessionClaim> decode(std::span<const std::uint8_t> in);
  friend bool operator==(const SessionClaim&, const SessionClaim&) = default;
};

/// Station -> robot, keyed Heartbeat: names the run the station wants running (the counter of the
/// keyed StartRun that started it), or 0 for none. One that does not name the current run stops it.
struct KeyedHeartbeat {
  static constexpr MessageType kType = MessageType::kHeartbeat;
  static constexpr std::size_t kPayloadSize = 9;
  std::uint32_t uptime_ms = 0;          ///< +0 [ms] u32
  std::uint8_t last_seen_sequence = 0;  ///< +4 u8
  std::uint32_t run = 0;                ///< +5 u32, run id wanted (0: none)
  std::optional<std::size_t> encode(std::span<std::uint8_t> out) const;
  static std::optional<KeyedHeartbeat> decode(std::span<const std::uint8_t> in);
  friend bool operator==(const KeyedHeartbeat&, const KeyedHeartbeat&) = default;
};

/// Station -> robot, keyed SetParameters in two parts (20 bytes do not fit 16): part 0 carries bytes
/// 0..9 of ParameterValues' encoding, part 1 bytes 10..19. The robot applies part 1 only when the
/// keyed frame accepted just before it was part 0 with counter one less; it then answers Parameters.
struct ParametersPart {
  static constexpr MessageType kType = MessageType::kSetParameters;
  static constexpr std::size_t kHalfSize = ParameterValues::kPayloadSize / 2;  // 10
  static constexpr std::size_t kPayloadSize = 1 + kHalfSize;                   // 11
  std::uint8_t part = 0;  ///< +0 u8, 0 or 1 (others rejected)
  std::array<std::uint8_t, kHalfSize> bytes{};
  std::optional<std::size_t> encode(std::span<std::uint8_t> out) const;
  static std::optional<ParametersPart> decode(std::span<const std::uint8_t> in);
  friend bool operator==(const ParametersPart&, const ParametersPart&) = default;
};
/// The two parts of `values`, and the values back from two parts (nullopt unless part numbers 0, 1 and
/// the joined bytes decode as ParameterValues).
std::array<ParametersPart, 2> split_parameters(const ParameterValues& values);
std::optional<ParameterValues> join_parameters(const ParametersPart& first, const ParametersPart& second);

inline constexpr std::size_t kDigestSize = 8;
using TrajectoryDigestBytes = std::array<std::uint8_t, kDigestSize>;

/// Station -> robot, keyed UploadBegin: the keyed digest of what follows instead of the CRC-32C hash.
struct KeyedUploadBegin {
  static constexpr MessageType kType = MessageType::kUploadBegin;
  static constexpr std::size_t kPayloadSize = 13;
  std::uint8_t upload_id = 0;        ///< +0 u8
  std::uint16_t sample_count = 0;    ///< +1 u16
  std::uint16_t sample_time_ms = 0;  ///< +3 [ms] u16
  TrajectoryDigestBytes digest{};    ///< +5 8 bytes, trajectory_digest of what follows
  std::optional<std::size_t> encode(std::span<std::uint8_t> out) const;
  static std::optional<KeyedUploadBegin> decode(std::span<const std::uint8_t> in);
  friend bool operator==(const KeyedUploadBegin&, const KeyedUploadBegin&) = default;
};

/// Why a keyed robot refused a frame (AuthRefused.reason).
enum class AuthRefusal : std::uint8_t {
  kBadTag = 1,        ///< the tag does not verify: another key, or the frame was altered
  kNoSession = 2,     ///< no nonce issued, or the session expired: say Hello again
  kStaleCounter = 3,  ///< counter not above the last accepted one: replayed or delivered late
  kKeyRequired = 4,   ///< an unkeyed frame of a type a keyed robot accepts only keyed
  kStaleNonce = 5,    ///< a claim under a nonce that is not the pending one: say Hello again
  kNotKeyed = 6,      ///< a keyed frame to a robot that holds no key
};

/// Robot -> station (the refused frame's source): a keyed robot refused a frame. At most one per
/// 100 ms; the robot counts every refusal.
struct AuthRefused {
  static constexpr MessageType kType = MessageType::kAuthRefused;
  static constexpr std::size_t kPayloadSize = 6;
  AuthRefusal reason = AuthRefusal::kBadTag;  ///< +0 u8, 1..6
  std::uint8_t refused_type = 0;              ///< +1 u8, the refused frame's type byte without the flag
  std::uint32_t counter = 0;                  ///< +2 u32, its counter (0 for an unkeyed frame)
  std::optional<std::size_t> encode(std::span<std::uint8_t> out) const;
  static std::optional<AuthRefused> decode(std::span<const std::uint8_t> in);
  friend bool operator==(const AuthRefused&, const AuthRefused&) = default;
};

/// Station -> robot over the robot's own USB serial port only (a robot refuses it from the radio):
/// store this key. Unkeyed (CRC); 32 bytes: serial only.
struct ProvisionKey {
  static constexpr MessageType kType = MessageType::kProvisionKey;
  static constexpr std::size_t kPayloadSize = kKeySize;
  LinkKey key{};
  std::optional<std::size_t> encode(std::span<std::uint8_t> out) const;
  static std::optional<ProvisionKey> decode(std::span<const std::uint8_t> in);
  friend bool operator==(const ProvisionKey&, const ProvisionKey&) = default;
};

enum class ProvisionOutcome : std::uint8_t { kStored = 0, kStorageFailed = 1, kBusy = 2 };

/// Robot -> station on the same USB serial port: the outcome and the stored key's check value.
struct ProvisionResult {
  static constexpr MessageType kType = MessageType::kProvisionResult;
  static constexpr std::size_t kPayloadSize = 5;
  ProvisionOutcome outcome = ProvisionOutcome::kStored;  ///< +0 u8, 0..2
  std::uint32_t check_value = 0;  ///< +1 u32, KeySchedule::check_value (0 unless stored)
  std::optional<std::size_t> encode(std::span<std::uint8_t> out) const;
  static std::optional<ProvisionResult> decode(std::span<const std::uint8_t> in);
  friend bool operator==(const ProvisionResult&, const ProvisionResult&) = default;
};

static_assert(keyed_frame_size<SessionClaim>() <= kRadioPayloadSize);
static_assert(keyed_frame_size<KeyedHeartbeat>() <= kRadioPayloadSize);
static_assert(keyed_frame_size<ParametersPart>() <= kRadioPayloadSize);
static_assert(keyed_frame_size<KeyedUploadBegin>() <= kRadioPayloadSize);
static_assert(keyed_frame_size<StartRun>() <= kRadioPayloadSize);
static_assert(raw_frame_size<NonceOffer>() <= kRadioPayloadSize);
static_assert(raw_frame_size<AuthRefused>() <= kRadioPayloadSize);

// ---------------------------------------------------------------------------------------------
// The keyed trajectory digest: first 8 bytes of HMAC-SHA-256(K_digest, sample_time_ms (u16 LE) |
// sample_count (u16 LE) | every sample's 20-byte wire encoding in index order): the bytes of the
// CRC-32C trajectory hash, under a key. Streaming, so the robot folds samples in as they arrive.
//
// A TrajectoryDigest holds state derived from K_digest (its HmacSha256): the member's destructor wipes it,
// so destroying the digest (the upload receiver's reset of its optional) leaves nothing of the key.

class TrajectoryDigest {
 public:
  TrajectoryDigest(const KeySchedule& keys, std::uint16_t sample_time_ms, std::uint16_t sample_count);
  void add(const TrajectorySampleWire& sample);
  std::uint16_t samples_added() const { return added_; }
  /// The digest; call once, after sample_count add()s.
  TrajectoryDigestBytes finish();

 private:
  HmacSha256 mac_;
  std::uint16_t added_ = 0;
};

TrajectoryDigestBytes trajectory_digest(const KeySchedule& keys, std::uint16_t sample_time_ms,
                                        std::span<const TrajectorySampleWire> samples);

// ---------------------------------------------------------------------------------------------
// The key file: one line of text, "trackstation-key-v1 " and 64 lowercase hex digits (the key), then
// "\n". Anything else is refused with the line and column of the first wrong byte.

inline constexpr std::size_t kKeyFileSize = 20 + 2 * kKeySize + 1;  // 85 bytes

enum class KeyFileError : std::uint8_t {
  kNone,
  kBadPrefix,  ///< does not start with "trackstation-key-v1 "
  kBadDigit,   ///< a byte that is not a lowercase hex digit where one belongs
  kTooShort,   ///< fewer than 64 hex digits
  kTrailing,   ///< anything but one "\n" (or nothing) after the digits
};
struct KeyFileResult {
  KeyFileError error = KeyFileError::kNone;
  std::size_t line = 1;    ///< 1-based, of the first wrong byte
  std::size_t column = 1;  ///< 1-based
  LinkKey key{};           ///< meaningful when error == kNone
};
KeyFileResult parse_key_file(std::span<const char> text);
/// Writes the kKeyFileSize bytes of the key file for `key` into `out` (false if it is too small).
bool format_key_file(const LinkKey& key, std::span<char> out);
/// A short text for an error ("does not start with \"trackstation-key-v1 \"", ...).
const char* describe(KeyFileError error);

}  // namespace ts::link
