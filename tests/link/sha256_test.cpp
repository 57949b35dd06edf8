// Known-answer tests of SHA-256 (FIPS 180-4 / NIST CSRC examples), HMAC-SHA-256 (RFC 4231 section 4,
// all seven test cases) and HKDF-SHA-256 (RFC 5869 appendix A.1-A.3), plus streaming and key-state
// properties. The station's cross-check against Qt is in tests/link_station/sha256_qt_test.cpp.
#include "trackstation/link/sha256.hpp"

#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

namespace ts::link {
namespace {

std::vector<std::uint8_t> bytes(std::string_view s) {
  return {s.begin(), s.end()};
}

std::vector<std::uint8_t> repeat(std::uint8_t b, std::size_t n) {
  return std::vector<std::uint8_t>(n, b);
}

std::vector<std::uint8_t> iota(std::uint8_t first, std::uint8_t last_inclusive) {
  std::vector<std::uint8_t> v;
  for (unsigned b = first; b <= last_inclusive; ++b) v.push_back(static_cast<std::uint8_t>(b));
  return v;
}

std::string hex(std::span<const std::uint8_t> d) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  for (const std::uint8_t b : d) {
    s += kDigits[b >> 4];
    s += kDigits[b & 15];
  }
  return s;
}

TEST(Sha256, FipsExamples) {
  EXPECT_EQ(hex(Sha256::digest({})), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(hex(Sha256::digest(bytes("abc"))),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // 448 bits: the padding's length field no longer fits the last block.
  EXPECT_EQ(hex(Sha256::digest(bytes("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"))),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(hex(Sha256::digest(bytes("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmno"
                                     "ijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu"))),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST(Sha256, MillionAsFedInUnevenPieces) {
  const std::vector<std::uint8_t> a = repeat('a', 1'000'000);
  Sha256 h;
  std::size_t at = 0;
  for (std::size_t piece = 1; at < a.size(); piece = piece * 7 % 131 + 1) {
    const std::size_t n = std::min(piece, a.size() - at);
    h.update(std::span<const std::uint8_t>(a).subspan(at, n));
    at += n;
  }
  EXPECT_EQ(h.bytes(), 1'000'000u);
  EXPECT_EQ(hex(h.finish()), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, EveryLengthAroundTheBlockMatchesOneGo) {
  // Streaming split at every point of every length up to three blocks gives the one-go digest.
  const std::vector<std::uint8_t> data = iota(0, 191);
  for (std::size_t n = 0; n <= data.size(); ++n) {
    const auto whole = Sha256::digest(std::span<const std::uint8_t>(data).first(n));
    for (std::size_t split = 0; split <= n; split += 13) {
      Sha256 h;
      h.update(std::span<const std::uint8_t>(data).first(split));
      h.update(std::span<const std::uint8_t>(data).subspan(split, n - split));
      ASSERT_EQ(h.finish(), whole) << "length " << n << " split " << split;
    }
  }
}

struct HmacCase {
  const char* name;
  std::vector<std::uint8_t> key;
  std::vector<std::uint8_t> data;
  const char* mac;          // RFC 4231, HMAC-SHA-256
  std::size_t truncate_to;  // bytes compared (test case 5 is truncated to 128 bits)
};

TEST(HmacSha256, Rfc4231) {
  const std::vector<HmacCase> cases = {
      {"4.2", repeat(0x0b, 20), bytes("Hi There"),
       "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7", 32},
      {"4.3", bytes("Jefe"), bytes("what do ya want for nothing?"),
       "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843", 32},
      {"4.4", repeat(0xaa, 20), repeat(0xdd, 50),
       "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe", 32},
      {"4.5", iota(0x01, 0x19), repeat(0xcd, 50),
       "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b", 32},
      {"4.6", repeat(0x0c, 20), bytes("Test With Truncation"), "a3b6167473100ee06e0c796c2955552b", 16},
      {"4.7", repeat(0xaa, 131), bytes("Test Using Larger Than Block-Size Key - Hash Key First"),
       "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54", 32},
      {"4.8", repeat(0xaa, 131),
       bytes("This is a test using a larger than block-size key and a larger than block-size data. The key "
             "needs to be hashed before being used by the HMAC algorithm."),
       "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2", 32},
  };
  for (const HmacCase& c : cases) {
    const HmacSha256Key key(c.key);
    const Sha256Digest mac = HmacSha256::mac(key, c.data);
    EXPECT_EQ(hex(std::span<const std::uint8_t>(mac).first(c.truncate_to)), c.mac) << "RFC 4231 " << c.name;
  }
}

TEST(HmacSha256, OneKeyStateServesManyMessagesAndStreams) {
  const HmacSha256Key key(bytes("Jefe"));
  const auto data = bytes("what do ya want for nothing?");
  HmacSha256 h(key);
  h.update(std::span<const std::uint8_t>(data).first(10));
  h.update(std::span<const std::uint8_t>(data).subspan(10));
  EXPECT_EQ(hex(h.finish()), "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  // The same key object again, after use: the precomputed states are not consumed.
  EXPECT_EQ(hex(HmacSha256::mac(key, data)),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
}

TEST(HmacSha256, WipedKeyNoLongerProducesTheMac) {
  HmacSha256Key key(repeat(0x0b, 20));
  key.wipe();
  for (const std::uint32_t w : key.inner()) EXPECT_EQ(w, 0u);
  for (const std::uint32_t w : key.outer()) EXPECT_EQ(w, 0u);
  EXPECT_NE(hex(HmacSha256::mac(key, bytes("Hi There"))),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
}

TEST(Sha256, WipeLeavesNoStateAndNoCount) {
  Sha256 h;
  h.update(repeat(0x5a, 70));  // a block compressed, 6 bytes pending
  ASSERT_EQ(h.bytes(), 70u);
  h.wipe();
  for (const std::uint32_t w : h.state()) EXPECT_EQ(w, 0u);
  EXPECT_EQ(h.bytes(), 0u);
  // The pending count is gone too: a wiped hash finishes alike whatever it had been fed.
  Sha256 other;
  other.update(bytes("abc"));
  other.wipe();
  EXPECT_EQ(hex(h.finish()), hex(other.finish()));
}

// A wiped HmacSha256 holds nothing of its key or its data (its outer state, its inner hash and the
// inner hash's pending bytes and count): two under different keys over different data finish alike.
TEST(HmacSha256, WipedHoldsNothingOfItsKeyOrItsData) {
  const HmacSha256Key a(repeat(0x0b, 20));
  const HmacSha256Key b(bytes("Jefe"));
  HmacSha256 ha(a);
  ha.update(bytes("Hi There"));
  HmacSha256 hb(b);
  hb.update(repeat(0xdd, 70));
  ha.wipe();
  hb.wipe();
  const std::string wiped = hex(ha.finish());
  EXPECT_EQ(wiped, hex(hb.finish()));
  EXPECT_NE(wiped, "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
}

// Wiping (explicitly or by the destructor) touches only the MAC object's copies: the key still serves.
TEST(HmacSha256, WipingOneLeavesTheKeyUsable) {
  const HmacSha256Key key(repeat(0x0b, 20));
  {
    HmacSha256 h(key);
    h.update(bytes("Hi There"));
    h.wipe();
    HmacSha256 destroyed(key);
    destroyed.update(bytes("Hi There"));
  }
  EXPECT_EQ(hex(HmacSha256::mac(key, bytes("Hi There"))),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  HmacSha256 again(key);
  again.update(bytes("Hi There"));
  EXPECT_EQ(hex(again.finish()), "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
}

TEST(WipeSecret, ZeroesEveryByte) {
  std::vector<std::uint8_t> secret = iota(1, 40);
  wipe_secret(std::span<std::uint8_t>(secret).subspan(3, 30));
  for (std::size_t i = 0; i < secret.size(); ++i)
    EXPECT_EQ(secret[i], i >= 3 && i < 33 ? 0 : i + 1) << "byte " << i;
}

TEST(EqualConstantTime, ComparesContentAndLength) {
  const auto a = bytes("0123456789abcdef");
  auto b = a;
  EXPECT_TRUE(equal_constant_time(a, b));
  for (std::size_t i = 0; i < b.size(); ++i) {
    b[i] ^= 0x01;
    EXPECT_FALSE(equal_constant_time(a, b)) << "byte " << i;
    b[i] ^= 0x01;
  }
  EXPECT_FALSE(equal_constant_time(a, std::span<const std::uint8_t>(a).first(15)));
  EXPECT_TRUE(equal_constant_time({}, {}));
}

struct HkdfCase {
  const char* name;
  std::vector<std::uint8_t> ikm, salt, info;
  std::size_t length;
  const char* prk;
  const char* okm;
};

TEST(HkdfSha256, Rfc5869) {
  const std::vector<HkdfCase> cases = {
      {"A.1", repeat(0x0b, 22), iota(0x00, 0x0c), iota(0xf0, 0xf9), 42,
       "077709362c2e32df0ddc3f0dc47bba6390b6c73bb50f9c3122ec844ad7c2b3e5",
       "3cb25f25faacd57a90434f64d0362f2a2d2d0a90cf1a5a4c5db02d56ecc4c5bf34007208d5b887185865"},
      {"A.2", iota(0x00, 0x4f), iota(0x60, 0xaf), iota(0xb0, 0xff), 82,
       "06a6b88c5853361a06104c9ceb35b45cef760014904671014a193f40c15fc244",
       "b11e398dc80327a1c8e7f78c596a49344f012eda2d4efad8a050cc4c19afa97c59045a99cac7827271cb41c65e590e09da32"
       "75600c2f09b8367793a9aca3db71cc30c58179ec3e87c14c01d5c1f3434f1d87"},
      {"A.3",
       repeat(0x0b, 22),
       {},
       {},
       42,
       "19ef24a32c717b167f33a91d6f648bdf96596776afdb6377ac434c1c293ccb04",
       "8da4e775a563c18f715f802a063c5a31b8a11f5c5ee1879ec3454e5f3c738d2d9d201395faa4b61a96c8"},
  };
  for (const HkdfCase& c : cases) {
    const Sha256Digest prk = hkdf_sha256_extract(c.salt, c.ikm);
    EXPECT_EQ(hex(prk), c.prk) << "RFC 5869 " << c.name;
    std::vector<std::uint8_t> okm(c.length);
    ASSERT_TRUE(hkdf_sha256_expand(prk, c.info, okm));
    EXPECT_EQ(hex(okm), c.okm) << "RFC 5869 " << c.name;
  }
}

TEST(HkdfSha256, RefusesMoreThan255Blocks) {
  const Sha256Digest prk = hkdf_sha256_extract({}, repeat(0x0b, 22));
  std::vector<std::uint8_t> out(255 * 32 + 1, 0x5a);
  EXPECT_FALSE(hkdf_sha256_expand(prk, {}, out));
  EXPECT_EQ(out, std::vector<std::uint8_t>(255 * 32 + 1, 0x5a));  // untouched
  out.resize(255 * 32);
  EXPECT_TRUE(hkdf_sha256_expand(prk, {}, out));
}

}  // namespace
}  // namespace ts::link
