// The FRDM-K64F RNGA driver's register sequence (firmware/board/k64f/.../rnga_random.hpp) on the host,
// against fake registers that follow registers.hpp's RNGA block: OR holds one word once the RNGA has
// generated it (SR[OREG_LVL] 1), reading it empties it; SECV and ERRI report failures.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "trackstation/firmware/k64f/rnga_random.hpp"

namespace ts::firmware::k64f {
namespace {

using namespace reg::rng;

class FakeRnga {
 public:
  // The register side (rnga_start / rnga_fill's Port).
  void set_scgc6(std::uint32_t bits) {
    scgc6 |= bits;
    log.push_back("scgc6|=" + std::to_string(bits));
  }
  void write_cr(std::uint32_t v) {
    cr = v;
    log.push_back("cr=" + std::to_string(v));
  }
  std::uint32_t read_sr() {
    ++sr_reads;
    // The RNGA runs only clocked and with GO; a word is ready after `latency` status reads.
    if ((scgc6 & reg::sim::kScgc6Rnga) == 0 || (cr & kCrGo) == 0) return 0;
    if (!have_word && !words.empty() && ++waited >= latency) {
      have_word = true;
      waited = 0;
    }
    std::uint32_t sr = status_extra;
    if (have_word) sr |= 1u << kSrOregLvlShift;
    return sr;
  }
  std::uint32_t read_or() {
    log.push_back("or");
    if (!have_word) {
      status_extra |= kSrOru | kSrErri;  // read while empty: an underflow
      return 0;
    }
    have_word = false;
    const std::uint32_t w = words.front();
    words.pop_front();
    return w;
  }

  std::uint32_t scgc6 = 0, cr = 0;
  std::uint32_t status_extra = 0;
  std::deque<std::uint32_t> words;
  int latency = 3;
  int waited = 0;
  bool have_word = false;
  int sr_reads = 0;
  std::vector<std::string> log;
};

TEST(K64fRnga, StartGatesTheClockThenRunsInHighAssuranceWithTheInterruptMasked) {
  FakeRnga f;
  rnga_start(f);
  ASSERT_EQ(f.log.size(), 2u);
  EXPECT_EQ(f.log[0], "scgc6|=" + std::to_string(1u << 9));  // SIM_SCGC6 RNGA [9] first
  EXPECT_EQ(f.cr, kCrGo | kCrHa | kCrIntm);
  EXPECT_EQ(f.cr & kCrSlp, 0u);
}

TEST(K64fRnga, FillWaitsForEachWordAndTakesItsBytesLittleEndian) {
  FakeRnga f;
  f.words = {0x44332211u, 0x88776655u, 0xCCBBAA99u};
  rnga_start(f);
  std::array<std::uint8_t, 10> out{};
  ASSERT_TRUE(rnga_fill(f, out));
  EXPECT_EQ(out, (std::array<std::uint8_t, 10>{0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88, 0x99, 0xAA}));
  // OR read only once a word was there: three reads, never an underflow.
  EXPECT_EQ(std::count(f.log.begin(), f.log.end(), "or"), 3);
  EXPECT_EQ(f.status_extra, 0u);
  EXPECT_EQ(f.sr_reads, 3 * f.latency);
}

TEST(K64fRnga, NoWordWithinThePollLimitAndErrorsFail) {
  FakeRnga idle;  // never started: no word ever comes
  std::array<std::uint8_t, 4> out{};
  EXPECT_FALSE(rnga_fill(idle, out, 50));
  EXPECT_EQ(idle.sr_reads, 50);
  EXPECT_EQ(std::count(idle.log.begin(), idle.log.end(), "or"), 0);  // OR never read empty

  FakeRnga violated;
  violated.words = {1};
  rnga_start(violated);
  violated.status_extra = kSrSecv;  // a security violation stopped it
  EXPECT_FALSE(rnga_fill(violated, out));

  FakeRnga underflow;
  underflow.words = {1};
  rnga_start(underflow);
  underflow.status_extra = kSrErri;
  EXPECT_FALSE(rnga_fill(underflow, out));
}

TEST(K64fRnga, ABootIdDrawnThroughTheHalSkipsAZeroWord) {
  struct Source final : hal::RandomSource {
    FakeRnga rnga;
    bool fill(std::span<std::uint8_t> out) override { return rnga_fill(rnga, out); }
  } source;
  source.rnga.words = {0u, 0xB007'1D00u};
  rnga_start(source.rnga);
  EXPECT_EQ(hal::draw_nonzero_u32(source), 0xB007'1D00u);
}

}  // namespace
}  // namespace ts::firmware::k64f
