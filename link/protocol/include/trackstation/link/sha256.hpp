#pragma once
// SHA-256 (FIPS 180-4), HMAC-SHA-256 (RFC 2104, FIPS 198-1) and HKDF-SHA-256 (RFC 5869): the
// primitives of the link's authentication (docs/protocol.md, "Authentication primitives").
//
// Portable like the rest of the protocol code: no heap, no exceptions, no RTTI; the firmware compiles
// the same source. Streaming everywhere (update() any number of times, then finish()), so a robot can
// fold a trajectory into a keyed digest chunk by chunk as it arrives instead of in one go at the end.
//
// HmacSha256Key holds the inner and outer compression states after the key block (key XOR ipad, key
// XOR opad), computed once per key: a MAC over a short frame then costs two compressions instead of
// four. Known-answer tests: FIPS 180-4 examples, RFC 4231 (HMAC) and RFC 5869 (HKDF) vectors, and on
// the station a comparison with Qt's QMessageAuthenticationCode (tests/link, tests/link_station).
//
// Secrets: HmacSha256Key's constructor wipes the padded key and the blocks made from it, its wipe() the
// states; an HmacSha256 overwrites everything it holds (the key's outer state, the running inner
// hash) when it dies, and finish() its temporary outer hash; HKDF wipes its key states and its last
// output block. A plain Sha256 is not secret and keeps its state until wipe() is called.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace ts::link {

inline constexpr std::size_t kSha256BlockSize = 64;
inline constexpr std::size_t kSha256DigestSize = 32;
using Sha256Digest = std::array<std::uint8_t, kSha256DigestSize>;

/// The eight 32-bit words of SHA-256's chaining state.
using Sha256State = std::array<std::uint32_t, 8>;

class Sha256 {
 public:
  Sha256();
  /// Resumes from a chaining state taken after `bytes_done` bytes (a multiple of the block size): the
  /// precomputed HMAC key states start here.
  Sha256(const Sha256State& state, std::uint64_t bytes_done);

  void update(std::span<const std::uint8_t> data);
  /// Pads, finishes and returns the digest. The object must not be updated afterwards (make a new one).
  Sha256Digest finish();

  /// The chaining state; meaningful only on a block boundary (bytes so far a multiple of 64).
  const Sha256State& state() const { return state_; }
  std::uint64_t bytes() const { return bytes_; }

  /// Overwrites the chaining state, the pending block and the counts with zeros (stores the compiler
  /// keeps even when the object dies next). Afterwards state() is all zero and bytes() 0; the object is
  /// good for nothing but another wipe() or its destruction.
  void wipe();

  static Sha256Digest digest(std::span<const std::uint8_t> data);

 private:
  Sha256State state_;
  std::array<std::uint8_t, kSha256BlockSize> block_{};
  std::size_t block_used_ = 0;
  std::uint64_t bytes_ = 0;
};

/// One SHA-256 compression of a 64-byte block into `state` (exposed for the benchmarks and tests).
void sha256_compress(Sha256State& state, const std::uint8_t* block);

/// A key made ready for HMAC-SHA-256: the compression states after (K' ^ ipad) and (K' ^ opad), where K'
/// is the key padded with zeros to 64 bytes, or its SHA-256 digest when longer than 64 bytes (RFC 2104).
class HmacSha256Key {
 public:
  explicit HmacSha256Key(std::span<const std::uint8_t> key);
  const Sha256State& inner() const { return inner_; }
  const Sha256State& outer() const { return outer_; }
  /// Overwrites the states (a key is secret; callers wipe it before the memory is reused).
  void wipe();

 private:
  Sha256State inner_{};
  Sha256State outer_{};
};

/// One MAC computation under a prepared key. It holds a copy of the key's outer state and an inner hash
/// that starts from the key's inner state: as secret as the key, so the destructor wipes them (a copy
/// wipes its own). The key it was made from is only read.
class HmacSha256 {
 public:
  explicit HmacSha256(const HmacSha256Key& key);
  HmacSha256(const HmacSha256&) = default;
  HmacSha256& operator=(const HmacSha256&) = default;
  ~HmacSha256() { wipe(); }

  void update(std::span<const std::uint8_t> data) { inner_.update(data); }
  /// The MAC; call once. The temporary outer hash is wiped before it returns.
  Sha256Digest finish();
  /// Overwrites the outer state and the inner hash (Sha256::wipe). A wiped object holds nothing of its
  /// key or its data: finish() then gives the same bytes for every wiped object, whatever its key.
  void wipe();

  static Sha256Digest mac(const HmacSha256Key& key, std::span<const std::uint8_t> data);

 private:
  Sha256State outer_;
  Sha256 inner_;
};

/// Overwrites `bytes` with zeros through volatile stores, which the compiler keeps even when the buffer
/// dies right after (a plain fill of a buffer that is not read again is a dead store it may drop).
void wipe_secret(std::span<std::uint8_t> bytes);

/// Compares two byte strings in time that depends only on their length (a MAC check must not tell an
/// attacker how many leading bytes of a forged tag were right). Different lengths compare unequal.
bool equal_constant_time(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b);

/// HKDF-Extract (RFC 5869 2.2): PRK = HMAC-SHA-256(salt, IKM); an empty salt means 32 zero bytes.
Sha256Digest hkdf_sha256_extract(std::span<const std::uint8_t> salt, std::span<const std::uint8_t> ikm);

/// HKDF-Expand (RFC 5869 2.3) into `out` (at most 255 * 32 bytes). False, with `out` untouched, if it is
/// longer than that.
bool hkdf_sha256_expand(std::span<const std::uint8_t> prk, std::span<const std::uint8_t> info,
                        std::span<std::uint8_t> out);

}  // namespace ts::link
