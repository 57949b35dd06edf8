#pragma once
// hal::RandomSource on the K64F's RNGA (Random Number Generator Accelerator, registers.hpp's RNGA
// block, K64 Sub-Family Reference Manual chapter "Random Number Generator Accelerator (RNGA)"): the
// robot's boot id.
//
//   rnga_start: gate its clock (SIM_SCGC6 RNGA), then CR = GO | HA | INTM: running, high assurance (a
//       security violation stops it and shows as SR[SECV], never as repeated output), interrupt masked.
//   rnga_fill: per 32-bit word, poll SR until OREG_LVL says OR holds a word (at most max_polls reads;
//       a word takes about 256 clocks of the RNGA's own oscillator), then read OR; its bytes go out
//       little-endian. false at a security violation (SECV), an underflow (ERRI) or when no word came
//       within max_polls.
//
// The sequence is a template on the register access (`Port`: set_scgc6(bits), write_cr(v), read_sr(),
// read_or()) so that the host build tests it against fake registers (tests/firmware_cross/
// k64f_rnga_test.cpp); RngaRandom is the board's, on the real registers.
//
// Context: the main loop only (the robot draws its boot id once, at construction).

#include <cstddef>
#include <cstdint>
#include <span>

#include "trackstation/firmware/hal/random.hpp"
#include "trackstation/firmware/k64f/registers.hpp"

namespace ts::firmware::k64f {

/// Reads of SR per word before giving up (far more than the RNGA needs at any bus clock).
inline constexpr std::uint32_t kRngaMaxPolls = 100'000;

template <typename Port>
void rnga_start(Port& port) {
  port.set_scgc6(reg::sim::kScgc6Rnga);
  port.write_cr(reg::rng::kCrGo | reg::rng::kCrHa | reg::rng::kCrIntm);
}

template <typename Port>
bool rnga_fill(Port& port, std::span<std::uint8_t> out, std::uint32_t max_polls = kRngaMaxPolls) {
  std::size_t i = 0;
  while (i < out.size()) {
    std::uint32_t polls = 0;
    for (;;) {
      const std::uint32_t sr = port.read_sr();
      if ((sr & (reg::rng::kSrSecv | reg::rng::kSrErri)) != 0) return false;
      if ((sr & reg::rng::kSrOregLvlMask) != 0) break;
      if (++polls >= max_polls) return false;
    }
    const std::uint32_t word = port.read_or();
    for (int k = 0; k < 4 && i < out.size(); ++k, ++i) out[i] = static_cast<std::uint8_t>(word >> (8 * k));
  }
  return true;
}

/// The board's RNGA registers.
struct RngaRegisters {
  void set_scgc6(std::uint32_t bits) {
    volatile std::uint32_t& scgc6 = reg::r32(reg::sim::kScgc6);
    scgc6 = scgc6 | bits;
  }
  void write_cr(std::uint32_t v) { reg::r32(reg::rng::kBase + reg::rng::kCr) = v; }
  std::uint32_t read_sr() { return reg::r32(reg::rng::kBase + reg::rng::kSr); }
  std::uint32_t read_or() { return reg::r32(reg::rng::kBase + reg::rng::kOr); }
};

class RngaRandom final : public hal::RandomSource {
 public:
  /// Starts the RNGA at the first fill().
  bool fill(std::span<std::uint8_t> out) override {
    if (!started_) {
      rnga_start(regs_);
      started_ = true;
    }
    return rnga_fill(regs_, out);
  }

 private:
  RngaRegisters regs_;
  bool started_ = false;
};

}  // namespace ts::firmware::k64f
