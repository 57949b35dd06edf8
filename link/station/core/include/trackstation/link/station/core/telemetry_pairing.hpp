#pragma once
// TelemetryPose + TelemetryControl with the same t_ms merged into one TelemetrySample, in either
// order. A half whose partner has not come within 2 s of newer samples (or of a restart of t), or
// that falls out of the 64 halves kept, counts as unpaired.

#include <cstdint>
#include <map>
#include <optional>

#include "trackstation/link/messages.hpp"

namespace ts::link::station {

class TelemetryPairing {
 public:
  static constexpr std::uint32_t kPairWindowMs = 2000;
  static constexpr std::size_t kMaxPending = 64;

  /// One half (exactly one of pose, control); the sample when it completes a pair.
  std::optional<TelemetrySample> add(std::uint32_t t_ms, const TelemetryPose* pose,
                                     const TelemetryControl* control);
  /// Forgets the halves waiting (a new run starts).
  void clear() { pending_.clear(); }
  std::uint64_t unpaired() const { return unpaired_; }

 private:
  struct Halves {
    std::optional<TelemetryPose> pose;
    std::optional<TelemetryControl> control;
  };
  std::map<std::uint32_t, Halves> pending_;
  std::uint64_t unpaired_ = 0;
};

}  // namespace ts::link::station
