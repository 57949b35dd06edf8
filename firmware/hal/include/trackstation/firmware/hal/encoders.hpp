#pragma once
// HAL: the two wheel encoders (quadrature counters on the motor shafts).
//
// Context: the main loop only (the robot's tick reads them at each control sample and at least every
// 10 ms: the counts accumulate in between). Non-blocking.

#include <cstdint>

namespace ts::firmware::hal {

/// Cumulative counts since power-on. They wrap modulo 2^32: take differences as
/// static_cast<std::int32_t>(now - before) (fine while a wheel turns < 2^31 counts between reads).
struct EncoderCounts {
  std::int32_t left = 0;
  std::int32_t right = 0;
};

class Encoders {
 public:
  virtual ~Encoders() = default;
  virtual EncoderCounts read() const = 0;
};

}  // namespace ts::firmware::hal
