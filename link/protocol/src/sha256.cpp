#include "trackstation/link/sha256.hpp"

#include <algorithm>

namespace ts::link {
namespace {

// FIPS 180-4 4.2.2: the first 32 bits of the fractional parts of the cube roots of the first 64 primes.
constexpr std::array<std::uint32_t, 64> kRound = {
    0x428a2f98u, 0x71374491u, 0xb5c0fbcfu, 0xe9b5dba5u, 0x3956c25bu, 0x59f111f1u, 0x923f82a4u, 0xab1c5ed5u,
    0xd807aa98u, 0x12835b01u, 0x243185beu, 0x550c7dc3u, 0x72be5d74u, 0x80deb1feu, 0x9bdc06a7u, 0xc19bf174u,
    0xe49b69c1u, 0xefbe4786u, 0x0fc19dc6u, 0x240ca1ccu, 0x2de92c6fu, 0x4a7484aau, 0x5cb0a9dcu, 0x76f988dau,
    0x983e5152u, 0xa831c66du, 0xb00327c8u, 0xbf597fc7u, 0xc6e00bf3u, 0xd5a79147u, 0x06ca6351u, 0x14292967u,
    0x27b70a85u, 0x2e1b2138u, 0x4d2c6dfcu, 0x53380d13u, 0x650a7354u, 0x766a0abbu, 0x81c2c92eu, 0x92722c85u,
    0xa2bfe8a1u, 0xa81a664bu, 0xc24b8b70u, 0xc76c51a3u, 0xd192e819u, 0xd6990624u, 0xf40e3585u, 0x106aa070u,
    0x19a4c116u, 0x1e376c08u, 0x2748774cu, 0x34b0bcb5u, 0x391c0cb3u, 0x4ed8aa4au, 0x5b9cca4fu, 0x682e6ff3u,
    0x748f82eeu, 0x78a5636fu, 0x84c87814u, 0x8cc70208u, 0x90befffau, 0xa4506cebu, 0xbef9a3f7u, 0xc67178f2u,
};

// FIPS 180-4 5.3.3: the first 32 bits of the fractional parts of the square roots of the first 8 primes.
constexpr Sha256State kInitial = {0x6a09e667u, 0xbb67ae85u, 0x3c6ef372u, 0xa54ff53au,
                                  0x510e527fu, 0x9b05688cu, 0x1f83d9abu, 0x5be0cd19u};

constexpr std::uint32_t rotr(std::uint32_t x, int n) {
  return (x >> n) | (x << (32 - n));
}

// FIPS 180-4 4.1.2, (4.4) to (4.7); each rotate is one ROR (or a shifted operand) on the Cortex-M4.
constexpr std::uint32_t big_sigma0(std::uint32_t x) {
  return rotr(x, 2) ^ rotr(x, 13) ^ rotr(x, 22);
}
constexpr std::uint32_t big_sigma1(std::uint32_t x) {
  return rotr(x, 6) ^ rotr(x, 11) ^ rotr(x, 25);
}
constexpr std::uint32_t small_sigma0(std::uint32_t x) {
  return rotr(x, 7) ^ rotr(x, 18) ^ (x >> 3);
}
constexpr std::uint32_t small_sigma1(std::uint32_t x) {
  return rotr(x, 17) ^ rotr(x, 19) ^ (x >> 10);
}
// Ch and Maj (4.2, 4.3), written with one operation fewer than the definitions.
constexpr std::uint32_t choose(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return z ^ (x & (y ^ z));
}
constexpr std::uint32_t majority(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return (x & y) | (z & (x | y));
}

// One round of 6.2.2 step 3 without the moves: the caller rotates the names of the working variables, so
// only d (which becomes e) and h (which becomes a) change. kw is K_t + W_t.
constexpr void sha_round(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t& d, std::uint32_t e,
                         std::uint32_t f, std::uint32_t g, std::uint32_t& h, std::uint32_t kw) {
  h += big_sigma1(e) + choose(e, f, g) + kw;  // T1
  d += h;
  h += big_sigma0(a) + majority(a, b, c);  // T1 + T2
}

// W_t for t = 8j .. 8j+7, j >= 2 (6.2.2 step 1), in the 16-word ring w, where W_t replaces W_{t-16}: cur is
// the half being replaced (w + (t & 8)), other the other half, so every index is a constant.
constexpr void schedule_word(std::uint32_t& w16, std::uint32_t w15, std::uint32_t w7, std::uint32_t w2) {
  w16 += small_sigma0(w15) + w7 + small_sigma1(w2);
}
constexpr void schedule8(std::uint32_t* cur, const std::uint32_t* other) {
  schedule_word(cur[0], cur[1], other[1], other[6]);
  schedule_word(cur[1], cur[2], other[2], other[7]);
  schedule_word(cur[2], cur[3], other[3], cur[0]);
  schedule_word(cur[3], cur[4], other[4], cur[1]);
  schedule_word(cur[4], cur[5], other[5], cur[2]);
  schedule_word(cur[5], cur[6], other[6], cur[3]);
  schedule_word(cur[6], cur[7], other[7], cur[4]);
  schedule_word(cur[7], other[0], cur[0], cur[5]);
}

constexpr std::uint32_t load_be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}

void store_be32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

constexpr std::uint8_t kIpad = 0x36;
constexpr std::uint8_t kOpad = 0x5c;

// Zeros through volatile stores: the compiler may not drop them as dead when the object dies next. Eight
// stores a step, so a wipe (on every MAC's path) costs one loop branch per eight stores, not per store.
template <typename T, std::size_t N>
void overwrite(std::array<T, N>& a) {
  static_assert(N % 8 == 0);
  volatile T* p = a.data();
  for (std::size_t i = 0; i < N; i += 8) {
    p[i] = 0;
    p[i + 1] = 0;
    p[i + 2] = 0;
    p[i + 3] = 0;
    p[i + 4] = 0;
    p[i + 5] = 0;
    p[i + 6] = 0;
    p[i + 7] = 0;
  }
}

template <typename T>
void overwrite(T& value) {
  volatile T* p = &value;
  *p = 0;
}

}  // namespace

void sha256_compress(Sha256State& state, const std::uint8_t* block) {
  // FIPS 180-4 6.2.2, eight rounds per iteration: after eight renamings the names are back in place.
  std::array<std::uint32_t, 16> w;
  for (std::size_t t = 0; t < 16; ++t) w[t] = load_be32(block + 4 * t);
  std::uint32_t a = state[0], b = state[1], c = state[2], d = state[3];
  std::uint32_t e = state[4], f = state[5], g = state[6], h = state[7];
  for (std::size_t t = 0; t < 64; t += 8) {
    std::uint32_t* cur = w.data() + (t & 8);
    if (t >= 16) schedule8(cur, w.data() + (~t & 8));
    const std::uint32_t* k = kRound.data() + t;
    sha_round(a, b, c, d, e, f, g, h, k[0] + cur[0]);
    sha_round(h, a, b, c, d, e, f, g, k[1] + cur[1]);
    sha_round(g, h, a, b, c, d, e, f, k[2] + cur[2]);
    sha_round(f, g, h, a, b, c, d, e, k[3] + cur[3]);
    sha_round(e, f, g, h, a, b, c, d, k[4] + cur[4]);
    sha_round(d, e, f, g, h, a, b, c, k[5] + cur[5]);
    sha_round(c, d, e, f, g, h, a, b, k[6] + cur[6]);
    sha_round(b, c, d, e, f, g, h, a, k[7] + cur[7]);
  }
  state[0] += a;
  state[1] += b;
  state[2] += c;
  state[3] += d;
  state[4] += e;
  state[5] += f;
  state[6] += g;
  state[7] += h;
}

Sha256::Sha256() : state_(kInitial) {}

Sha256::Sha256(const Sha256State& state, std::uint64_t bytes_done) : state_(state), bytes_(bytes_done) {}

void Sha256::update(std::span<const std::uint8_t> data) {
  bytes_ += data.size();
  std::size_t i = 0;
  if (block_used_ > 0) {
    const std::size_t take = std::min(data.size(), kSha256BlockSize - block_used_);
    std::copy_n(data.data(), take, block_.data() + block_used_);
    block_used_ += take;
    i = take;
    if (block_used_ < kSha256BlockSize) return;
    sha256_compress(state_, block_.data());
    block_used_ = 0;
  }
  for (; i + kSha256BlockSize <= data.size(); i += kSha256BlockSize) sha256_compress(state_, data.data() + i);
  const std::size_t rest = data.size() - i;
  std::copy_n(data.data() + i, rest, block_.data());
  block_used_ = rest;
}

Sha256Digest Sha256::finish() {
  // FIPS 180-4 5.1.1: 0x80, zeros to 56 mod 64, then the message length in bits, big-endian.
  const std::uint64_t bits = bytes_ * 8u;
  block_[block_used_++] = 0x80;
  if (block_used_ > 56) {
    std::fill(block_.begin() + static_cast<std::ptrdiff_t>(block_used_), block_.end(), std::uint8_t{0});
    sha256_compress(state_, block_.data());
    block_used_ = 0;
  }
  std::fill(block_.begin() + static_cast<std::ptrdiff_t>(block_used_), block_.begin() + 56, std::uint8_t{0});
  store_be32(block_.data() + 56, static_cast<std::uint32_t>(bits >> 32));
  store_be32(block_.data() + 60, static_cast<std::uint32_t>(bits));
  sha256_compress(state_, block_.data());
  block_used_ = 0;
  Sha256Digest out;
  for (std::size_t i = 0; i < 8; ++i) store_be32(out.data() + 4 * i, state_[i]);
  return out;
}

void Sha256::wipe() {
  overwrite(state_);
  overwrite(block_);
  overwrite(block_used_);
  overwrite(bytes_);
}

Sha256Digest Sha256::digest(std::span<const std::uint8_t> data) {
  Sha256 h;
  h.update(data);
  return h.finish();
}

HmacSha256Key::HmacSha256Key(std::span<const std::uint8_t> key) {
  std::array<std::uint8_t, kSha256BlockSize> padded{};
  if (key.size() > kSha256BlockSize) {
    Sha256 h;  // its pending block holds the key's tail, its digest is K'
    h.update(key);
    Sha256Digest d = h.finish();
    std::copy(d.begin(), d.end(), padded.begin());
    h.wipe();
    overwrite(d);
  } else {
    std::copy(key.begin(), key.end(), padded.begin());
  }
  std::array<std::uint8_t, kSha256BlockSize> block;
  for (std::size_t i = 0; i < kSha256BlockSize; ++i) block[i] = static_cast<std::uint8_t>(padded[i] ^ kIpad);
  inner_ = kInitial;
  sha256_compress(inner_, block.data());
  for (std::size_t i = 0; i < kSha256BlockSize; ++i) block[i] = static_cast<std::uint8_t>(padded[i] ^ kOpad);
  outer_ = kInitial;
  sha256_compress(outer_, block.data());
  // The padded key and the blocks derived from it are as secret as the key.
  overwrite(padded);
  overwrite(block);
}

void HmacSha256Key::wipe() {
  overwrite(inner_);
  overwrite(outer_);
}

HmacSha256::HmacSha256(const HmacSha256Key& key)
    : outer_(key.outer()), inner_(key.inner(), kSha256BlockSize) {}

Sha256Digest HmacSha256::finish() {
  Sha256Digest inner = inner_.finish();
  Sha256 outer(outer_, kSha256BlockSize);  // starts from the key's outer state
  outer.update(inner);
  const Sha256Digest mac = outer.finish();
  outer.wipe();
  overwrite(inner);
  return mac;
}

void HmacSha256::wipe() {
  overwrite(outer_);
  inner_.wipe();
}

Sha256Digest HmacSha256::mac(const HmacSha256Key& key, std::span<const std::uint8_t> data) {
  HmacSha256 h(key);
  h.update(data);
  return h.finish();
}

void wipe_secret(std::span<std::uint8_t> bytes) {
  volatile std::uint8_t* p = bytes.data();
  for (std::size_t i = 0; i < bytes.size(); ++i) p[i] = 0;
}

bool equal_constant_time(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
  if (a.size() != b.size()) return false;
  std::uint8_t diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff = static_cast<std::uint8_t>(diff | (a[i] ^ b[i]));
  return diff == 0;
}

Sha256Digest hkdf_sha256_extract(std::span<const std::uint8_t> salt, std::span<const std::uint8_t> ikm) {
  const std::array<std::uint8_t, kSha256DigestSize> zeros{};
  HmacSha256Key key(salt.empty() ? std::span<const std::uint8_t>(zeros) : salt);
  const Sha256Digest prk = HmacSha256::mac(key, ikm);
  key.wipe();
  return prk;
}

bool hkdf_sha256_expand(std::span<const std::uint8_t> prk, std::span<const std::uint8_t> info,
                        std::span<std::uint8_t> out) {
  if (out.size() > 255 * kSha256DigestSize) return false;
  HmacSha256Key key(prk);
  Sha256Digest t{};
  std::size_t t_size = 0;  // T(0) is empty
  std::size_t done = 0;
  for (std::uint8_t counter = 1; done < out.size(); ++counter) {
    // T(i) = HMAC(PRK, T(i-1) | info | i)
    HmacSha256 h(key);
    h.update(std::span<const std::uint8_t>(t).first(t_size));
    h.update(info);
    h.update(std::span<const std::uint8_t>(&counter, 1));
    t = h.finish();
    t_size = t.size();
    const std::size_t take = std::min(t.size(), out.size() - done);
    std::copy_n(t.data(), take, out.data() + done);
    done += take;
  }
  key.wipe();
  overwrite(t);  // the last block of output key material
  return true;
}

}  // namespace ts::link
