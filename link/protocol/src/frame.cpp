#include "trackstation/link/frame.hpp"

#include <cstring>

#include "trackstation/link/auth.hpp"
#include "trackstation/link/crc32c.hpp"
#include "trackstation/link/sha256.hpp"
#include "trackstation/link/wire.hpp"

namespace ts::link {

std::optional<std::size_t> seal_raw_frame(const Header& header, std::size_t payload_size,
                                          std::span<std::uint8_t> out) {
  if (payload_size > kMaxPayloadSize) return std::nullopt;
  const std::size_t n = kHeaderSize + payload_size + kCrcSize;
  if (out.size() < n) return std::nullopt;
  // The size is checked above: the bytes go in directly, no per-byte checks.
  std::uint8_t* const o = out.data();
  o[0] = header.version;
  o[1] = static_cast<std::uint8_t>(header.type);
  o[2] = header.source;
  o[3] = header.destination;
  o[4] = header.sequence;
  const std::uint32_t crc = crc32c(out.first(kHeaderSize + payload_size));
  std::uint8_t* const c = o + kHeaderSize + payload_size;
  for (std::size_t i = 0; i < kCrcSize; ++i)
    c[i] = static_cast<std::uint8_t>(crc >> (8 * i));  // little-endian
  return n;
}

std::optional<std::size_t> encode_raw_frame(const Header& header, std::span<const std::uint8_t> payload,
                                            std::span<std::uint8_t> out) {
  if (payload.size() > kMaxPayloadSize || out.size() < kHeaderSize + payload.size() + kCrcSize)
    return std::nullopt;
  if (!payload.empty()) std::memcpy(out.data() + kHeaderSize, payload.data(), payload.size());
  return seal_raw_frame(header, payload.size(), out);
}

std::optional<std::size_t> encode_frame(const Header& header, std::span<const std::uint8_t> payload,
                                        std::span<std::uint8_t> out) {
  std::array<std::uint8_t, kMaxFrameSize> raw;  // not zeroed: encode_raw_frame writes every byte that is read
  const auto raw_size = encode_raw_frame(header, payload, raw);
  if (!raw_size) return std::nullopt;
  const auto encoded = cobs_encode(std::span<const std::uint8_t>(raw).first(*raw_size), out);
  if (!encoded || *encoded >= out.size()) return std::nullopt;
  out[*encoded] = 0x00;
  return *encoded + 1;
}

RawFrameResult parse_raw_frame(std::span<const std::uint8_t> raw) {
  RawFrameResult r;
  if (raw.size() < kMinFrameSize) {
    r.error = RawFrameError::kTooShort;
    return r;
  }
  const bool keyed = (raw[1] & kKeyedTypeFlag) != 0;
  if (keyed) {
    // No CRC: the tag (checked later by verify_keyed_frame) covers corruption too.
    if (raw.size() < kMinKeyedFrameSize) {
      r.error = RawFrameError::kTooShort;
      return r;
    }
  } else {
    const auto body = raw.first(raw.size() - kCrcSize);
    WireReader crc_reader(raw.last(kCrcSize));
    if (crc32c(body) != crc_reader.u32()) {
      r.error = RawFrameError::kCrc;
      return r;
    }
  }
  if (raw[0] != kProtocolVersion) {
    r.error = RawFrameError::kVersion;
    return r;
  }
  r.frame.header.version = raw[0];
  r.frame.header.type = static_cast<MessageType>(raw[1] & static_cast<std::uint8_t>(~kKeyedTypeFlag));
  r.frame.header.source = raw[2];
  r.frame.header.destination = raw[3];
  r.frame.header.sequence = raw[4];
  r.frame.raw = raw;
  if (keyed) {
    r.frame.keyed = true;
    r.frame.counter = static_cast<std::uint32_t>(raw[4]) | (static_cast<std::uint32_t>(raw[5]) << 8) |
                      (static_cast<std::uint32_t>(raw[6]) << 16) | (static_cast<std::uint32_t>(raw[7]) << 24);
    r.frame.payload = raw.subspan(kHeaderSize + kCounterExtensionSize, raw.size() - kMinKeyedFrameSize);
  } else {
    r.frame.payload = raw.subspan(kHeaderSize, raw.size() - kMinFrameSize);
  }
  return r;
}

void SequenceTracker::observe(std::uint8_t source, std::uint8_t sequence, LinkCounters& counters) {
  if (seen_.test(source)) {
    const std::uint8_t last = last_[source];
    if (sequence == last) {
      ++counters.duplicates;
    } else {
      const auto gap = static_cast<std::uint8_t>(sequence - static_cast<std::uint8_t>(last + 1));
      if (gap != 0) {
        ++counters.sequence_gaps;
        counters.lost_frames += gap;
      }
    }
  }
  seen_.set(source);
  last_[source] = sequence;
}

std::optional<FrameView> Deframer::take_run(std::span<const std::uint8_t>& bytes) {
  // Same result as feeding byte by byte: non-zero bytes append until the buffer is full, one more
  // makes the frame oversized (skipped to the next delimiter); a delimiter ends the frame.
  const auto* const delimiter = static_cast<const std::uint8_t*>(std::memchr(bytes.data(), 0, bytes.size()));
  const std::size_t run =
      delimiter != nullptr ? static_cast<std::size_t>(delimiter - bytes.data()) : bytes.size();
  const bool delimited = delimiter != nullptr;
  const std::size_t consumed = delimited ? run + 1 : run;
  counters_.bytes += consumed;
  if (!skipping_ && run > 0) {
    if (run > encoded_.size() - length_) {
      ++counters_.oversized;
      skipping_ = true;
      length_ = 0;
    } else {
      std::memcpy(encoded_.data() + length_, bytes.data(), run);
      length_ += run;
    }
  }
  bytes = bytes.subspan(consumed);
  if (!delimited) return std::nullopt;
  const bool had_frame = length_ > 0 && !skipping_;
  skipping_ = false;
  if (!had_frame) {
    length_ = 0;
    return std::nullopt;  // empty frame (idle delimiters) or end of a skipped oversized one
  }
  auto frame = finish();
  length_ = 0;
  return frame;
}

void Deframer::wipe_finished_frames() {
  wipe_secret(decoded_);
  wipe_secret(std::span<std::uint8_t>(encoded_).subspan(length_));
}

std::optional<FrameView> Deframer::finish() {
  const auto n = cobs_decode(std::span<const std::uint8_t>(encoded_).first(length_), decoded_);
  if (!n) {
    ++counters_.cobs_errors;
    return std::nullopt;
  }
  const auto parsed = parse_raw_frame(std::span<const std::uint8_t>(decoded_).first(*n));
  switch (parsed.error) {
    case RawFrameError::kTooShort:
      ++counters_.too_short;
      return std::nullopt;
    case RawFrameError::kCrc:
      ++counters_.crc_errors;
      return std::nullopt;
    case RawFrameError::kVersion:
      ++counters_.bad_version;
      // Only a CRC frame's version byte is known to be what the sender wrote; a keyed frame's is
      // unchecked until its tag is.
      if ((decoded_[1] & kKeyedTypeFlag) == 0) last_bad_version_ = decoded_[0];
      return std::nullopt;
    case RawFrameError::kNone:
      break;
  }
  ++counters_.good_frames;
  sequences_.observe(parsed.frame.header.source, parsed.frame.header.sequence, counters_);
  return parsed.frame;
}

}  // namespace ts::link
