#include "trackstation/link/crc32c.hpp"

namespace ts::link {

std::uint32_t crc32c(std::span<const std::uint8_t> bytes) {
  return crc32c_update(kCrc32cInit, bytes) ^ kCrc32cXorOut;
}

// The table is right if the published check value comes out, at compile time.
namespace {
constexpr std::array<std::uint8_t, 9> kCheckInput{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
static_assert((crc32c_update(kCrc32cInit, kCheckInput) ^ kCrc32cXorOut) == kCrc32cCheck);
}  // namespace

}  // namespace ts::link
