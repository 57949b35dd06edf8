#pragma once
// The station-side conversion of a core trajectory to the upload's wire samples, for the firmware tests.

#include <vector>

#include "trackstation/core/trajectory.hpp"
#include "trackstation/link/upload.hpp"

namespace ts::firmware::testing {

/// One wire sample per reference sample (t = index * Ts), in single precision.
inline std::vector<link::TrajectorySampleWire> wire_samples(const core::Trajectory& t) {
  std::vector<link::TrajectorySampleWire> out;
  for (const core::ReferenceSample& s : t.samples) {
    out.push_back({static_cast<float>(s.x_m), static_cast<float>(s.y_m), static_cast<float>(s.theta_rad),
                   static_cast<float>(s.v_mps), static_cast<float>(s.omega_radps)});
  }
  return out;
}

}  // namespace ts::firmware::testing
