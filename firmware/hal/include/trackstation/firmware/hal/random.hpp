#pragma once
// HAL: a source of random bytes (the robot's boot id, docs/protocol.md "Hello").
//
// Context: the main loop only (the robot draws its boot id once, at construction). fill() blocks at
// most as long as the backend needs for the bytes asked (the K64F's RNGA: about 256 bus clocks per
// 32-bit word) and never allocates or throws.
// Backends: host (HostRandom: Linux getrandom(2)); k64f (RngaRandom: the RNGA peripheral); mps2
// (SeededRandom: QEMU's mps2 has no RNG, the launcher hands a seed in, expanded by splitmix64; a
// test seed, not entropy).

#include <cstddef>
#include <cstdint>
#include <span>

namespace ts::firmware::hal {

class RandomSource {
 public:
  virtual ~RandomSource() = default;
  /// Fills `out` with random bytes; false if the source failed (nothing usable in `out`).
  virtual bool fill(std::span<std::uint8_t> out) = 0;
};

/// A non-zero u32 from `source` (little-endian from 4 bytes), redrawn on 0, at most `attempts` draws;
/// 0 if the source failed or gave 0 every time.
inline std::uint32_t draw_nonzero_u32(RandomSource& source, int attempts = 8) {
  for (int i = 0; i < attempts; ++i) {
    std::uint8_t b[4] = {};
    if (!source.fill(b)) continue;
    const std::uint32_t v = static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
                            static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
    if (v != 0) return v;
  }
  return 0;
}

/// splitmix64 (Steele, Lea, Flood 2014; the seeding generator of xoshiro): a small, well-known
/// expansion of a 64-bit seed into a stream. Deterministic: a test seed, not entropy.
class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) : state_(seed) {}
  constexpr std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

/// A RandomSource from a seed (the emulated board, tests): splitmix64's stream, little-endian.
class SeededRandom final : public RandomSource {
 public:
  explicit SeededRandom(std::uint64_t seed) : rng_(seed) {}
  bool fill(std::span<std::uint8_t> out) override {
    std::size_t i = 0;
    while (i < out.size()) {
      const std::uint64_t v = rng_.next();
      for (int k = 0; k < 8 && i < out.size(); ++k, ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * k));
    }
    return true;
  }

 private:
  SplitMix64 rng_;
};

}  // namespace ts::firmware::hal
