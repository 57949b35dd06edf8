// COBS known-answer tests (Cheshire & Baker; the Wikipedia example table, including the 254- and
// 255-byte runs) and a round-trip property test.
#include "trackstation/link/cobs.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace ts::link {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes encode(const Bytes& in) {
  Bytes out(cobs_max_encoded_size(in.size()));
  const auto n = cobs_encode(in, out);
  EXPECT_TRUE(n.has_value());
  out.resize(n.value_or(0));
  return out;
}

std::optional<Bytes> decode(const Bytes& in) {
  Bytes out(in.size() + 1);
  const auto n = cobs_decode(in, out);
  if (!n) return std::nullopt;
  out.resize(*n);
  return out;
}

Bytes range(int first, int last) {  // inclusive
  Bytes b;
  for (int v = first; v <= last; ++v) b.push_back(static_cast<std::uint8_t>(v));
  return b;
}

Bytes cat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

struct Vector {
  const char* name;
  Bytes raw;
  Bytes encoded;
};

std::vector<Vector> reference_vectors() {
  return {
      {"empty", {}, {0x01}},
      {"zero", {0x00}, {0x01, 0x01}},
      {"two_zeros", {0x00, 0x00}, {0x01, 0x01, 0x01}},
      {"zero_inside", {0x11, 0x22, 0x00, 0x33}, {0x03, 0x11, 0x22, 0x02, 0x33}},
      {"no_zero", {0x11, 0x22, 0x33, 0x44}, {0x05, 0x11, 0x22, 0x33, 0x44}},
      {"trailing_zeros", {0x11, 0x00, 0x00, 0x00}, {0x02, 0x11, 0x01, 0x01, 0x01}},
      {"run_254", range(0x01, 0xFE), cat({0xFF}, range(0x01, 0xFE))},
      {"run_255_from_00", range(0x00, 0xFE), cat({0x01, 0xFF}, range(0x01, 0xFE))},
      {"run_255_from_01", range(0x01, 0xFF), cat(cat({0xFF}, range(0x01, 0xFE)), {0x02, 0xFF})},
      {"run_255_from_02", cat(range(0x02, 0xFF), {0x00}), cat(cat({0xFF}, range(0x02, 0xFF)), {0x01, 0x01})},
      {"run_255_from_03", cat(range(0x03, 0xFF), {0x00, 0x01}),
       cat(cat({0xFE}, range(0x03, 0xFF)), {0x02, 0x01})},
  };
}

TEST(Cobs, ReferenceVectorsEncode) {
  for (const auto& v : reference_vectors()) EXPECT_EQ(encode(v.raw), v.encoded) << v.name;
}

TEST(Cobs, ReferenceVectorsDecode) {
  for (const auto& v : reference_vectors()) {
    const auto d = decode(v.encoded);
    ASSERT_TRUE(d.has_value()) << v.name;
    EXPECT_EQ(*d, v.raw) << v.name;
  }
}

TEST(Cobs, EncodeOverflowIsNullopt) {
  const Bytes raw{0x11, 0x22, 0x00, 0x33};
  for (std::size_t cap = 0; cap < 5; ++cap) {
    Bytes out(cap);
    EXPECT_FALSE(cobs_encode(raw, out).has_value()) << cap;
  }
  const Bytes run = range(0x01, 0xFE);
  Bytes out(254);
  EXPECT_FALSE(cobs_encode(run, out).has_value());
}

TEST(Cobs, DecodeRejectsMalformed) {
  EXPECT_FALSE(decode({0x00}).has_value());              // zero code byte
  EXPECT_FALSE(decode({0x03, 0x11}).has_value());        // truncated block
  EXPECT_FALSE(decode({0x03, 0x11, 0x00}).has_value());  // zero inside a block
  EXPECT_FALSE(decode({0xFF}).has_value());              // truncated full block
}

TEST(Cobs, DecodeOverflowIsNullopt) {
  const Bytes enc{0x05, 0x11, 0x22, 0x33, 0x44};
  Bytes out(3);
  EXPECT_FALSE(cobs_decode(enc, out).has_value());
}

/// The encoding by its definition, one byte at a time (no fast paths): the reference for the word-at-a-time
/// encoder.
Bytes reference_encode(const Bytes& in) {
  Bytes out{0};
  std::size_t code_at = 0;
  std::uint8_t code = 1;
  for (const std::uint8_t b : in) {
    if (code == 0xFF) {
      out[code_at] = code;
      code_at = out.size();
      out.push_back(0);
      code = 1;
    }
    if (b == 0) {
      out[code_at] = code;
      code_at = out.size();
      out.push_back(0);
      code = 1;
    } else {
      out.push_back(b);
      ++code;
    }
  }
  out[code_at] = code;
  return out;
}

// cobs_encode copies four bytes at a time and finds the zeros among them with a mask: every
// length, every alignment of input and output, and the bytes that defeat a naive zero-byte mask (0x01 above
// a 0x00 borrows into it, 0x80 has only the top bit) give the reference's bytes.
TEST(Cobs, WordAtATimeEncodeEqualsTheByteWiseReference) {
  std::mt19937 rng(6);
  const std::uint8_t tricky[] = {0x00, 0x01, 0x80, 0x81, 0x7F, 0xFF, 0xFE, 0x00};
  for (std::size_t len = 0; len <= 260; ++len) {
    for (std::size_t offset = 0; offset < 4; ++offset) {
      for (int rep = 0; rep < 4; ++rep) {
        Bytes storage(len + offset);
        for (std::size_t i = 0; i < len; ++i) {
          const auto r = static_cast<std::uint8_t>(rng());
          storage[offset + i] =
              rep == 0 ? r : (rep == 1 ? tricky[r % 8] : (rep == 2 ? (r < 128 ? 0 : 1) : 0x01));
        }
        const Bytes raw(storage.begin() + static_cast<std::ptrdiff_t>(offset), storage.end());
        Bytes out(cobs_max_encoded_size(len) + offset);
        const auto n = cobs_encode(std::span<const std::uint8_t>(storage).subspan(offset),
                                   std::span<std::uint8_t>(out).subspan(offset));
        ASSERT_TRUE(n.has_value()) << len;
        const Bytes got(out.begin() + static_cast<std::ptrdiff_t>(offset),
                        out.begin() + static_cast<std::ptrdiff_t>(offset + *n));
        ASSERT_EQ(got, reference_encode(raw)) << "length " << len << ", offset " << offset << ", rep " << rep;
      }
    }
  }
}

TEST(Cobs, RoundTripRandomBuffers) {
  std::mt19937 rng(20240603);
  for (std::size_t len = 0; len <= 600; ++len) {
    for (int rep = 0; rep < 3; ++rep) {
      Bytes raw(len);
      // rep 0: uniform bytes; rep 1: mostly zeros; rep 2: no zeros (long runs)
      for (auto& b : raw) {
        const auto r = static_cast<std::uint8_t>(rng());
        b = rep == 0
                ? r
                : (rep == 1 ? static_cast<std::uint8_t>(r < 200 ? 0 : r) : static_cast<std::uint8_t>(r | 1));
      }
      const Bytes enc = encode(raw);
      ASSERT_LE(enc.size(), cobs_max_encoded_size(len));
      for (const auto b : enc) ASSERT_NE(b, 0) << len;
      const auto dec = decode(enc);
      ASSERT_TRUE(dec.has_value()) << len;
      ASSERT_EQ(*dec, raw) << len;
    }
  }
}

}  // namespace
}  // namespace ts::link
