#pragma once
// The MCAP container's bytes (https://mcap.dev/spec): magic, opcodes, little-endian fields, CRC-32.
// The log writer and reader build on it; tests check it against the spec's values.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace ts::logs::mcap {

/// 0x89 'M' 'C' 'A' 'P' '0' '\r' '\n' at both ends of the file.
inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
/// Every record: opcode u8, content length u64 LE, content.
inline constexpr std::size_t kRecordPrefix = 9;

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// CRC-32 (ISO-HDLC, zlib's: reflected 0xEDB88320, init and xorout 0xFFFFFFFF), incremental:
/// crc = crc32_update(crc32_update(0, a), b) == crc32 of a then b. "123456789" -> 0xCBF43926.
std::uint32_t crc32_update(std::uint32_t crc, const std::uint8_t* data, std::size_t size);

/// Appends little-endian fields to a byte string.
struct Out {
  std::string bytes;
  void u8(std::uint8_t v) { bytes.push_back(static_cast<char>(v)); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  /// u32 length + bytes (MCAP String and Bytes).
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes.append(s);
  }
  void raw(std::string_view s) { bytes.append(s); }

 private:
  void put(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  }
};

/// The n-byte (n <= 8) little-endian value at p; the caller has checked the bounds.
inline std::uint64_t read_le(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

/// Reads little-endian fields from a span; ok() turns false (and stays false) on any overrun.
class In {
 public:
  In(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(get(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(get(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
  std::uint64_t u64() { return get(8); }
  std::string str() {
    const std::uint32_t n = u32();
    if (!ok_ || static_cast<std::size_t>(end_ - p_) < n) {
      ok_ = false;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(p_), n);
    p_ += n;
    return s;
  }
  /// Skips a u32-length-prefixed block (MCAP Map or Bytes).
  void skip_block() {
    const std::uint32_t n = u32();
    if (!ok_ || static_cast<std::size_t>(end_ - p_) < n) {
      ok_ = false;
      return;
    }
    p_ += n;
  }
  /// The bytes left, in place (no copy); the reader is at the end afterwards.
  std::string_view rest_view() {
    const std::string_view v(reinterpret_cast<const char*>(p_), static_cast<std::size_t>(end_ - p_));
    p_ = end_;
    return v;
  }
  std::string rest() {
    std::string s(reinterpret_cast<const char*>(p_), static_cast<std::size_t>(end_ - p_));
    p_ = end_;
    return s;
  }
  bool ok() const { return ok_; }
  bool at_end() const { return ok_ && p_ == end_; }

 private:
  std::uint64_t get(int n) {
    if (!ok_ || end_ - p_ < n) {
      ok_ = false;
      return 0;
    }
    const std::uint64_t v = read_le(p_, n);
    p_ += n;
    return v;
  }
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  bool ok_ = true;
};

}  // namespace ts::logs::mcap
