#pragma once
// The HAL's random source on the host (trackstation-robot-sim, the station's in-process robot, host
// tests): Linux getrandom(2) from the kernel's pool (the same entropy as /dev/urandom).

#include <cstdint>
#include <span>

#include "trackstation/firmware/hal/random.hpp"

namespace ts::firmware::host {

class HostRandom final : public hal::RandomSource {
 public:
  /// getrandom(out, 0), repeated after EINTR and short reads; false on any other error.
  bool fill(std::span<std::uint8_t> out) override;
};

}  // namespace ts::firmware::host
