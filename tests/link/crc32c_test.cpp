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

}  // namespace
}  // namespace ts::link
