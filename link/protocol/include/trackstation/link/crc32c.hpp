#pragma once
// CRC-32C (Castagnoli), the frame check of the link protocol (docs/protocol.md, "CRC").
//
//   width 32, poly 0x1EDC6F41 (reflected 0x82F63B78), init 0xFFFFFFFF,
//   refin true, refout true, xorout 0xFFFFFFFF, check("123456789") = 0xE3069283.
//
// Chosen over CRC-16/CCITT-FALSE because a radio link sees burst errors and a 16-bit check lets
// about 1 in 65536 corrupted frames through; CRC-32C detects every burst up to 32 bits and every
// 1- to 5-bit error in frames of our size (Castagnoli 1993; also iSCSI, RFC 3720, SCTP, ext4).
// Table-driven, slicing by 4 (four 256-entry tables, 4 KiB, generated at compile time: four bytes per
// step, Kounavis & Berry 2008); no heap, no exceptions.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>

namespace ts::link {

namespace detail {
inline constexpr std::uint32_t kCrc32cPolyReflected = 0x82F63B78u;

constexpr std::array<std::uint32_t, 256> make_crc32c_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int bit = 0; bit < 8; ++bit) c = (c & 1u) ? (c >> 1) ^ kCrc32cPolyReflected : (c >> 1);
    table[i] = c;
  }
  return table;
}
inline constexpr std::array<std::uint32_t, 256> kCrc32cTable = make_crc32c_table();

/// Slicing tables: kCrc32cSlices[k][i] is the CRC state after byte i followed by k zero bytes.
constexpr std::array<std::array<std::uint32_t, 256>, 4> make_crc32c_slices() {
  std::array<std::array<std::uint32_t, 256>, 4> slices{};
  slices[0] = kCrc32cTable;
  for (std::size_t k = 1; k < 4; ++k) {
    for (std::size_t i = 0; i < 256; ++i) {
      const std::uint32_t prev = slices[k - 1][i];
      slices[k][i] = (prev >> 8) ^ kCrc32cTable[prev & 0xFFu];
    }
  }
  return slices;
}
inline constexpr std::array<std::array<std::uint32_t, 256>, 4> kCrc32cSlices = make_crc32c_slices();

/// Four bytes as a little-endian word: one (unaligned) load where the target is little-endian (the
/// Cortex-M4 and x86 load unaligned words), byte by byte at compile time and on big-endian targets.
constexpr std::uint32_t load_le32(const std::uint8_t* p) {
  if (!std::is_constant_evaluated() && std::endian::native == std::endian::little) {
    std::uint32_t v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
}  // namespace detail

inline constexpr std::uint32_t kCrc32cInit = 0xFFFFFFFFu;
inline constexpr std::uint32_t kCrc32cXorOut = 0xFFFFFFFFu;
inline constexpr std::uint32_t kCrc32cCheck = 0xE3069283u;  // crc32c("123456789")

/// Incremental form: state = crc32c_update(kCrc32cInit, ...) ...; result = state ^ kCrc32cXorOut.
constexpr std::uint32_t crc32c_update(std::uint32_t state, std::span<const std::uint8_t> bytes) {
  const auto& t = detail::kCrc32cSlices;
  std::size_t i = 0;
  for (; i + 4 <= bytes.size(); i += 4) {
    state ^= detail::load_le32(bytes.data() + i);
    state =
        t[3][state & 0xFFu] ^ t[2][(state >> 8) & 0xFFu] ^ t[1][(state >> 16) & 0xFFu] ^ t[0][state >> 24];
  }
  for (; i < bytes.size(); ++i) state = t[0][(state ^ bytes[i]) & 0xFFu] ^ (state >> 8);
  return state;
}

/// CRC-32C of a whole buffer.
std::uint32_t crc32c(std::span<const std::uint8_t> bytes);

}  // namespace ts::link
