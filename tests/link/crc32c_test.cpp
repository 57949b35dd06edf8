// Known-answer tests: CRC-32C check value and the iSCSI vectors of RFC 3720, appendix B.4.
#include "trackstation/link/crc32c.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string_view>

namespace ts::link {
namespace {

std::uint32_t crc_of(std::string_view s) {
  return crc32c(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
}

TEST(Crc32c, CheckValue) {
  EXPECT_EQ(crc_of("123456789"), 0xE3069283u);
}

TEST(Crc32c, EmptyIsZero) {
  EXPECT_EQ(crc32c({}), 0x00000000u);
}

TEST(Crc32c, Rfc3720Vectors) {
  std::array<std::uint8_t, 32> zeros{};
  EXPECT_EQ(crc32c(zeros), 0x8A9136AAu);
  std::array<std::uint8_t, 32> ones{};
  ones.fill(0xFF);
  EXPECT_EQ(crc32c(ones), 0x62A8AB43u);
  std::array<std::uint8_t, 32> up{};
  std::array<std::uint8_t, 32> down{};
  for (std::size_t i = 0; i < 32; ++i) {
    up[i] = static_cast<std::uint8_t>(i);
    down[i] = static_cast<std::uint8_t>(31 - i);
  }
  EXPECT_EQ(crc32c(up), 0x46DD794Eu);
  EXPECT_EQ(crc32c(down), 0x113FDB5Cu);
}

TEST(Crc32c, IncrementalEqualsWhole) {
  const std::string_view s = "123456789";
  const auto* p = reinterpret_cast<const std::uint8_t*>(s.data());
  std::uint32_t state = kCrc32cInit;
  state = crc32c_update(state, std::span(p, 4));
  state = crc32c_update(state, std::span(p + 4, 5));
  EXPECT_EQ(state ^ kCrc32cXorOut, kCrc32cCheck);
}

/// The CRC bit by bit (the reflected polynomial, no table): the reference for the sliced, word-loading one.
std::uint32_t bitwise_crc32c(std::span<const std::uint8_t> bytes) {
  std::uint32_t c = kCrc32cInit;
  for (const std::uint8_t b : bytes) {
    c ^= b;
    for (int bit = 0; bit < 8; ++bit) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : (c >> 1);
  }
  return c ^ kCrc32cXorOut;
}

// The sliced CRC loads four bytes as one little-endian word: every start alignment and every
// length up to 40 bytes agree with the bitwise definition, and the compile-time path with the run-time one.
TEST(Crc32c, UnalignedWordLoadsEqualTheBitwiseDefinition) {
  std::array<std::uint8_t, 48> buffer{};
  for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = static_cast<std::uint8_t>(i * 37u + 11u);
  for (std::size_t offset = 0; offset < 4; ++offset) {
    for (std::size_t len = 0; len <= 40; ++len) {
      const auto bytes = std::span<const std::uint8_t>(buffer).subspan(offset, len);
      EXPECT_EQ(crc32c(bytes), bitwise_crc32c(bytes)) << "offset " << offset << ", length " << len;
    }
  }
  constexpr std::array<std::uint8_t, 9> kCheck{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  static_assert((crc32c_update(kCrc32cInit, kCheck) ^ kCrc32cXorOut) == kCrc32cCheck);  // compile time
  EXPECT_EQ(crc32c(kCheck), kCrc32cCheck);
}

}  // namespace
}  // namespace ts::link
