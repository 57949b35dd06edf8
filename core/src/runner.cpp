#include "trackstation/core/runner.hpp"

#include "trackstation/core/huge_pages.hpp"

namespace ts::core {

RunResult run_closed_loop(const Trajectory& trajectory, TrackingController& controller, Plant& plant,
                          const Pose& initial_pose, const DriveGeometry& geometry) {
  RunResult result;
  result.controller = std::string(controller.name());
  result.segments = trajectory.segments;
  reserve_huge(result.samples, trajectory.samples.size());
  controller.reset();
  plant.reset(initial_pose);
  const double dt = trajectory.sample_time_s;
  bool saturated_before = false;
  WheelSpeeds measured_before{};
  for (std::size_t k = 0; k < trajectory.samples.size(); ++k) {
    const ReferenceSample& ref = trajectory.samples[k];
    RunSample s;
    s.reference = ref;
    s.pose = plant.measured_pose();
    s.true_pose = plant.true_pose();
    s.wheel_measured = measured_before;
    s.measured = body_from_wheel_speeds(measured_before, geometry.wheel_base_m);
    s.saturated = saturated_before;
    s.control = controller.step(ref, s.pose, dt);
    s.wheel_command = wheel_speeds_from_body(s.control.command, geometry.wheel_base_m);
    result.samples.push_back(s);
    if (k + 1 < trajectory.samples.size()) {
      plant.advance(s.control.command, trajectory.samples[k + 1].t_s - ref.t_s);
      measured_before = plant.measured_wheel_speeds();
      saturated_before = plant.saturated();
    }
  }
  return result;
}

}  // namespace ts::core
