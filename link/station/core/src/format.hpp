#pragma once
// Number formatting for the station core's texts, as the station has always written them:
// %g (six significant digits), %.9g for floats read back, %.1f for seconds, 0x%08x for hashes.

#include <cstdint>
#include <cstdio>
#include <string>

namespace ts::link::station::detail {

inline std::string format(const char* spec, double v) {
  char buffer[64];
  const int n = std::snprintf(buffer, sizeof buffer, spec, v);
  return std::string(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
}
/// Six significant digits, trailing zeros dropped: 3, 0.5, 1.02.
inline std::string g(double v) {
  return format("%g", v);
}
inline std::string hex32(std::uint32_t v) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "0x%08x", v);
  return buffer;
}

}  // namespace ts::link::station::detail
