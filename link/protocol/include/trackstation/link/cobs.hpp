#pragma once
// Consistent Overhead Byte Stuffing (Cheshire & Baker, IEEE/ACM ToN 1999) with 0x00 as the frame
// delimiter. The encoded bytes contain no 0x00; the caller appends the delimiter.
// Output goes into caller-provided spans; both functions return the number of bytes written, or
// std::nullopt if the output is too small (encode/decode) or the input is malformed (decode).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace ts::link {

/// Worst-case encoded size of n input bytes (one code byte per started block of 254), delimiter excluded.
constexpr std::size_t cobs_max_encoded_size(std::size_t n) {
  return n + n / 254 + 1;
}

/// Encodes `in` into `out` (no trailing delimiter). nullopt if `out` is too small.
std::optional<std::size_t> cobs_encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

/// Decodes one COBS block sequence `in` (without the delimiter) into `out`. nullopt if `in` holds a
/// 0x00, a code byte points past the end (truncated), or `out` is too small. Empty input decodes to 0 bytes.
std::optional<std::size_t> cobs_decode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

}  // namespace ts::link
