#pragma once
// The closed loop: at each control sample t_k the controller reads the pose the plant reports
// (odometry), computes (v, omega), and the plant applies it until t_{k+1}.

#include <vector>

#include "trackstation/core/controller.hpp"
#include "trackstation/core/plant.hpp"
#include "trackstation/core/trajectory.hpp"

namespace ts::core {

struct RunSample {
  ReferenceSample reference;
  Pose pose;                   // the pose the controller used at this sample
  ControlOutput control;       // command, error e1 e2 e3, gains
  WheelSpeeds wheel_command;   // Eqs. 1-2 of the command [m/s]
  WheelSpeeds wheel_measured;  // measured over the interval before this sample [m/s]
  BodyVelocity measured;       // Eqs. 3-4 of wheel_measured
  Pose true_pose;              // ground truth (equals pose on the ideal plant)
  bool saturated{false};       // a limit was hit in the interval before this sample
};

struct RunResult {
  std::string controller;
  std::vector<RunSample> samples;
  std::vector<SegmentSpan> segments;
};

/// Runs the trajectory from `initial_pose` to its last sample. The controller and plant are
/// reset first. Deterministic: the same inputs (and plant seed) give the same result.
RunResult run_closed_loop(const Trajectory& trajectory, TrackingController& controller, Plant& plant,
                          const Pose& initial_pose, const DriveGeometry& geometry);

}  // namespace ts::core
