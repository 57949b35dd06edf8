#include "trackstation/logs/mcap_format.hpp"

#include <zlib.h>

namespace ts::logs::mcap {

std::uint32_t crc32_update(std::uint32_t crc, const std::uint8_t* data, std::size_t size) {
  // zlib's crc32 is this CRC (same polynomial, init, reflection and xorout; its running value is
  // the finished CRC, as here), about twice as fast as a slicing-by-8 table loop.
  if (size == 0) return crc;
  return static_cast<std::uint32_t>(crc32_z(crc, data, size));
}

}  // namespace ts::logs::mcap
