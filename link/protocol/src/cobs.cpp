#include "trackstation/link/cobs.hpp"

#include <bit>
#include <cstring>

namespace ts::link {

// Each block is a code byte c (1..255) followed by c-1 non-zero data bytes. A block with c < 255
// stands for its data followed by a 0x00 (except the last block); a block with c == 255 carries 254
// data bytes and no zero. A new block is opened only when another input byte comes, so a run of
// exactly 254 non-zero bytes ends in 0xFF with no trailing empty block.
std::optional<std::size_t> cobs_encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  if (out.empty()) return std::nullopt;
  if (in.size() <= 254 && out.size() >= cobs_max_encoded_size(in.size())) {
    // Fits, and no block can reach 255 bytes (a run of 254 non-zero bytes ends the input): each byte is
    // copied as it is, and a zero becomes the code of the block it closes (its distance to the last
    // code position).
    std::uint8_t* code = out.data();
    std::uint8_t* w = code + 1;
    const std::uint8_t* p = in.data();
    const std::uint8_t* const end = p + in.size();
    if constexpr (std::endian::native == std::endian::little) {
      // Four bytes per step: copied as one (unaligned) word, then each zero byte among them, lowest
      // address first, becomes the code of the block it closes. The zero mask is exact (0x80 in each
      // zero byte and nowhere else: (b & 0x7F) + 0x7F carries into bit 7 exactly when the low seven
      // bits are not all zero, and never into the next byte), so no byte is misread.
      while (end - p >= 4) {
        std::uint32_t v;
        std::memcpy(&v, p, sizeof v);
        std::memcpy(w, &v, sizeof v);
        std::uint32_t zeros = ~(((v & 0x7F7F7F7Fu) + 0x7F7F7F7Fu) | v | 0x7F7F7F7Fu);
        while (zeros != 0) {
          std::uint8_t* const z = w + (std::countr_zero(zeros) >> 3);
          *code = static_cast<std::uint8_t>(z - code);
          code = z;
          zeros &= zeros - 1;
        }
        p += 4;
        w += 4;
      }
    }
    while (p != end) {  // the last 0-3 bytes (all of them on a big-endian target)
      const std::uint8_t b = *p++;
      *w = b;
      if (b == 0) [[unlikely]] {
        *code = static_cast<std::uint8_t>(w - code);
        code = w;
      }
      ++w;
    }
    *code = static_cast<std::uint8_t>(w - code);
    return static_cast<std::size_t>(w - out.data());
  }
  if (out.size() >= cobs_max_encoded_size(in.size())) {
    // Fits whatever the data: the same blocks without the per-byte capacity checks.
    std::uint8_t* const o = out.data();
    std::size_t code_at = 0;
    std::size_t pos = 1;
    std::uint8_t code = 1;
    for (const std::uint8_t b : in) {
      if (code == 0xFF) {
        o[code_at] = code;
        code_at = pos++;
        code = 1;
      }
      if (b == 0) {
        o[code_at] = code;
        code_at = pos++;
        code = 1;
      } else {
        o[pos++] = b;
        ++code;
      }
    }
    o[code_at] = code;
    return pos;
  }
  std::size_t code_at = 0;
  std::size_t pos = 1;
  std::uint8_t code = 1;
  for (const std::uint8_t b : in) {
    if (code == 0xFF) {  // full block: close it (no implied zero) and open the next
      out[code_at] = code;
      if (pos >= out.size()) return std::nullopt;
      code_at = pos++;
      code = 1;
    }
    if (b == 0) {
      out[code_at] = code;
      if (pos >= out.size()) return std::nullopt;
      code_at = pos++;
      code = 1;
    } else {
      if (pos >= out.size()) return std::nullopt;
      out[pos++] = b;
      ++code;
    }
  }
  out[code_at] = code;
  return pos;
}

std::optional<std::size_t> cobs_decode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  std::size_t i = 0;
  std::size_t pos = 0;
  while (i < in.size()) {
    const std::uint8_t code = in[i++];
    if (code == 0) return std::nullopt;
    const std::size_t data = code - 1u;
    if (data > in.size() - i) return std::nullopt;     // truncated block
    if (data > out.size() - pos) return std::nullopt;  // output too small
    for (std::size_t k = 0; k < data; ++k) {
      const std::uint8_t b = in[i + k];
      if (b == 0) return std::nullopt;
      out[pos + k] = b;
    }
    i += data;
    pos += data;
    if (code != 0xFF && i < in.size()) {
      if (pos >= out.size()) return std::nullopt;
      out[pos++] = 0;
    }
  }
  return pos;
}

}  // namespace ts::link
