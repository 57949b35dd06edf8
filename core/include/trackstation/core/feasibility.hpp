#pragma once
// Does a trajectory's feedforward fit a robot? Every interval where a wheel speed or wheel
// acceleration implied by (v_r, omega_r) exceeds the profile's limit, and by how much.

#include <string>
#include <vector>

#include "trackstation/core/robot_profile.hpp"
#include "trackstation/core/trajectory.hpp"

namespace ts::core {

enum class LimitKind { kLeftWheelSpeed, kRightWheelSpeed, kLeftWheelAccel, kRightWheelAccel };
const char* to_string(LimitKind kind);

struct Violation {
  LimitKind kind;
  double t_start_s{0};
  double t_end_s{0};  // inclusive: the last violating sample (or interval end for accelerations)
  double peak{0};     // largest |value| in the interval [m/s or m/s^2]
  double limit{0};
  double excess() const { return peak - limit; }
};

/// An instantaneous heading change of the reference: the feedforward does not turn the robot
/// there (omega_r = 0); the feedback has to.
struct HeadingJump {
  double t_s{0};
  double delta_rad{0};
};

struct TrajectorySummary {
  double duration_s{0};
  double path_length_m{0};
  double max_abs_v_mps{0};
  double max_abs_omega_radps{0};
  double max_abs_wheel_speed_mps{0};
  double max_abs_wheel_accel_mps2{0};
};

struct FeasibilityReport {
  TrajectorySummary summary;
  std::vector<Violation> violations;
  std::vector<HeadingJump> heading_jumps;
  bool feasible() const { return violations.empty(); }
};

FeasibilityReport check_feasibility(const Trajectory& trajectory, const DriveGeometry& geometry,
                                    const RobotLimits& limits);

}  // namespace ts::core
