#pragma once
// Run metrics, per run and per segment.

#include <optional>
#include <string>
#include <vector>

#include "trackstation/core/robot_profile.hpp"
#include "trackstation/core/runner.hpp"

namespace ts::core {

struct MetricsOptions {
  double settle_band_position_m{0.02};   // settled: position error within this ...
  double settle_band_heading_rad{0.05};  // ... and |e3| within this, until the segment ends
};

struct SegmentMetrics {
  std::string label;
  double t_start_s{0}, t_end_s{0};
  std::size_t samples{0};
  double rms_position_error_m{0}, max_position_error_m{0};
  double rms_abs_e3_rad{0}, max_abs_e3_rad{0};
  double final_position_error_m{0}, final_abs_e3_rad{0};
  /// Time from the segment's start until the errors stay within the band to its end;
  /// empty when they never do.
  std::optional<double> settling_time_s;
  double max_abs_v_mps{0}, max_abs_omega_radps{0};
  double max_abs_wheel_command_mps{0}, max_abs_wheel_measured_mps{0};
  double saturated_time_s{0};  // samples with a saturated interval, or a command above the limit, times Ts
};

struct RunMetrics {
  SegmentMetrics run;
  std::vector<SegmentMetrics> segments;
};

/// Position error uses the pose the controller saw (what telemetry carries on a real run).
RunMetrics compute_metrics(const RunResult& result, double sample_time_s, const RobotLimits& limits,
                           const MetricsOptions& options = {});

}  // namespace ts::core
