// The FRDM-K64F backend's register arithmetic (firmware/board/k64f/.../arithmetic.hpp) and its ring
// buffer, compiled for the host: the parts of the board backend that do not touch a register.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <span>
#include <vector>

#include "trackstation/firmware/hal/byte_ring.hpp"
#include "trackstation/firmware/k64f/arithmetic.hpp"

namespace ts::firmware::k64f {
namespace {

double baud_of(std::uint32_t clock_hz, UartDivisors d) {
  return static_cast<double>(clock_hz) / (16.0 * (d.sbr + d.brfa / 32.0));
}

TEST(K64fUartDivisors, GivesTheReferenceManualsDivisorsFor115200At120MHz) {
  const UartDivisors d = uart_divisors(120'000'000, 115'200);
  EXPECT_EQ(d.sbr, 65u);  // 120e6 / (16 x 115200) = 65.10
  EXPECT_EQ(d.brfa, 3u);  // 0.10 x 32 = 3.33
  EXPECT_NEAR(baud_of(120'000'000, d) / 115'200.0, 1.0, 0.0005);
}

TEST(K64fUartDivisors, StaysWithinAFewTenthsOfAPercentOverCommonRates) {
  for (const std::uint32_t baud :
       {9'600u, 19'200u, 38'400u, 57'600u, 115'200u, 230'400u, 460'800u, 921'600u}) {
    const UartDivisors d = uart_divisors(120'000'000, baud);
    ASSERT_GT(d.sbr, 0u) << baud;
    EXPECT_LT(d.brfa, 32u) << baud;
    EXPECT_NEAR(baud_of(120'000'000, d) / baud, 1.0, 0.002) << baud;
  }
}

TEST(K64fUartDivisors, RefusesRatesTheThirteenBitDivisorCannotMake) {
  EXPECT_EQ(uart_divisors(120'000'000, 0).sbr, 0u);
  EXPECT_EQ(uart_divisors(120'000'000, 10'000'000).sbr, 0u);  // SBR would be 0
  EXPECT_EQ(uart_divisors(120'000'000, 900).sbr, 0u);         // SBR 8333 > 8191
  EXPECT_GT(uart_divisors(120'000'000, 1'000).sbr, 0u);       // SBR 7500
}

TEST(K64fPwmDuty, IsProportionalToTheSpeedAndClamped) {
  constexpr std::uint32_t period = 3000;
  EXPECT_EQ(pwm_duty_ticks(0.0f, 7.5f, period), 0u);
  EXPECT_EQ(pwm_duty_ticks(3.75f, 7.5f, period), 1500u);
  EXPECT_EQ(pwm_duty_ticks(-3.75f, 7.5f, period), 1500u);  // direction is a separate pin
  EXPECT_EQ(pwm_duty_ticks(7.5f, 7.5f, period), period);   // CnV > MOD: 100 %
  EXPECT_EQ(pwm_duty_ticks(100.0f, 7.5f, period), period);
  EXPECT_EQ(pwm_duty_ticks(std::numeric_limits<float>::quiet_NaN(), 7.5f, period), 0u);
  EXPECT_EQ(pwm_duty_ticks(1.0f, 0.0f, period), 0u);
}

TEST(K64fCounter16, ExtendsAcrossTheSixteenBitWrapBothWays) {
  std::uint16_t last = 65'530;
  EXPECT_EQ(counter16_step(4, last), 10);  // 65530 -> 65535 -> 0 -> 4
  EXPECT_EQ(last, 4);
  EXPECT_EQ(counter16_step(65'526, last), -14);  // backwards through 0
  EXPECT_EQ(counter16_step(65'526, last), 0);
  last = 0;
  EXPECT_EQ(counter16_step(32'767, last), 32'767);  // the largest step it can tell
}

TEST(K64fCounter16, SumsToTheTrueCountOverManyWraps) {
  std::uint16_t last = 0;
  std::int32_t count = 0;
  std::int64_t truth = 0;
  std::uint16_t hardware = 0;
  for (int i = 0; i < 5000; ++i) {  // 5000 reads of +150 counts, then back
    const std::int32_t step = i < 2500 ? 150 : -150;
    hardware = static_cast<std::uint16_t>(hardware + step);
    truth += step;
    count = wrapping_add(count, counter16_step(hardware, last));
    ASSERT_EQ(count, truth) << i;
  }
  EXPECT_EQ(count, 0);
}

TEST(K64fWrappingAdd, WrapsModuloTwoToTheThirtyTwo) {
  EXPECT_EQ(wrapping_add(std::numeric_limits<std::int32_t>::max(), 1),
            std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(wrapping_add(std::numeric_limits<std::int32_t>::min(), -1),
            std::numeric_limits<std::int32_t>::max());
}

TEST(ByteRing, HoldsExactlyItsCapacityAndKeepsOrderAcrossTheWrap) {
  hal::ByteRing<8> ring;
  EXPECT_EQ(ring.size(), 0u);
  std::uint8_t b = 0;
  EXPECT_FALSE(ring.pop(b));
  for (std::uint8_t round = 0; round < 5; ++round) {
    for (std::uint8_t i = 0; i < 8; ++i) ASSERT_TRUE(ring.push(static_cast<std::uint8_t>(round * 8 + i)));
    EXPECT_FALSE(ring.push(0xFF));  // full: refused, nothing overwritten
    EXPECT_EQ(ring.free(), 0u);
    for (std::uint8_t i = 0; i < 5; ++i) {
      ASSERT_TRUE(ring.pop(b));
      EXPECT_EQ(b, round * 8 + i);
    }
    EXPECT_EQ(ring.size(), 3u);
    for (std::uint8_t i = 5; i < 8; ++i) {
      ASSERT_TRUE(ring.pop(b));
      EXPECT_EQ(b, round * 8 + i);
    }
    EXPECT_FALSE(ring.pop(b));
  }
}

TEST(ByteRing, ManyBytesAtOnceTakeWhatFitsAndKeepOrderAcrossTheWrap) {
  // Against a plain queue: pushes of 0..11 bytes and pops of 0..9, so the copies split at every
  // position of the wrap, the ring is filled past its capacity and drained from empty.
  hal::ByteRing<8> ring;
  std::deque<std::uint8_t> model;
  std::uint8_t next_in = 0;
  std::array<std::uint8_t, 12> in{};
  std::array<std::uint8_t, 10> out{};
  for (int round = 0; round < 200; ++round) {
    const auto k = static_cast<std::size_t>((round * 7) % 12);
    for (std::size_t i = 0; i < k; ++i) in[i] = static_cast<std::uint8_t>(next_in + i);
    const std::size_t room = 8 - model.size();
    const std::size_t pushed = ring.push(std::span<const std::uint8_t>(in).first(k));
    ASSERT_EQ(pushed, std::min(k, room)) << "round " << round;
    for (std::size_t i = 0; i < pushed; ++i) model.push_back(in[i]);
    next_in = static_cast<std::uint8_t>(next_in + pushed);
    ASSERT_EQ(ring.size(), model.size());

    const auto m = static_cast<std::size_t>((round * 3) % 10);
    const std::size_t popped = ring.pop(std::span<std::uint8_t>(out).first(m));
    ASSERT_EQ(popped, std::min(m, model.size())) << "round " << round;
    for (std::size_t i = 0; i < popped; ++i) {
      ASSERT_EQ(out[i], model.front()) << "round " << round << ", byte " << i;
      model.pop_front();
    }
  }
  // The byte-wise calls see the same ring.
  std::uint8_t b = 0;
  while (!model.empty()) {
    ASSERT_TRUE(ring.pop(b));
    EXPECT_EQ(b, model.front());
    model.pop_front();
  }
  EXPECT_FALSE(ring.pop(b));
}

// The interrupt handler's form (uart_fifo.hpp): bytes handed one by one through push_from/pop_to with one
// index update per call, against a plain queue, across every position of the wrap.
TEST(ByteRing, PushFromAndPopToTakeWhatFitsAndKeepOrderAcrossTheWrap) {
  hal::ByteRing<8> ring;
  std::deque<std::uint8_t> model;
  std::uint8_t next_in = 0;
  for (int round = 0; round < 200; ++round) {
    const auto k = static_cast<std::size_t>((round * 5) % 11);
    std::size_t asked = 0;
    const std::size_t taken = ring.push_from(k, [&] {
      ++asked;
      return static_cast<std::uint8_t>(next_in + asked - 1);
    });
    ASSERT_EQ(taken, std::min(k, 8 - model.size())) << "round " << round;
    ASSERT_EQ(asked, taken) << "get() called for bytes that did not fit";
    for (std::size_t i = 0; i < taken; ++i) model.push_back(static_cast<std::uint8_t>(next_in + i));
    next_in = static_cast<std::uint8_t>(next_in + taken);
    const auto m = static_cast<std::size_t>((round * 3) % 10);
    std::vector<std::uint8_t> got;
    const std::size_t popped = ring.pop_to(m, [&](std::uint8_t b) { got.push_back(b); });
    ASSERT_EQ(popped, std::min(m, model.size()));
    ASSERT_EQ(got.size(), popped);
    for (const auto b : got) {
      ASSERT_EQ(b, model.front());
      model.pop_front();
    }
    ASSERT_EQ(ring.size(), model.size());
  }
}

}  // namespace
}  // namespace ts::firmware::k64f
