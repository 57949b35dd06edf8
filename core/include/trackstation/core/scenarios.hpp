#pragma once
// Named robustness scenarios (docs/controllers.md, "Robustness scenarios"): how the simulated robot
// departs from the model the controller and its odometry assume. Usable by simulate, compare and
// sweep (--scenario NAME[:K=V,...], repeatable, at most once per name):
//
//   slip                a fraction of both wheels' rim speed lost at the ground over a time window
//   encoder-noise       read noise on every encoder reading (odometry's input)
//   latency             the command computed at t_k reaches the motor drivers at t_k + delay_s
//   wrong-wheel-radius  the true wheel radius is factor x the profile's (which the odometry and the
//                       wheel-speed conversion keep using)
//
// ScenarioPlant is the wheel-level robot with these effects; with none it equals RobotPlant bit for
// bit. Thread: one thread at a time per plant; advance() does not allocate. Time is an argument.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "trackstation/core/controller_registry.hpp"
#include "trackstation/core/odometry.hpp"
#include "trackstation/core/plant.hpp"

namespace ts::core {

struct ScenarioInfo {
  std::string_view name;
  std::string_view summary;
  std::span<const ControllerParameterSpec> parameters;
};

/// A scenario and its parameters as given (defaults for the rest).
struct ScenarioChoice {
  std::string name;
  ControllerParameters parameters;
};

std::vector<std::string> scenario_names();
std::span<const ScenarioInfo> scenario_infos();

/// What the scenarios do to the plant, merged.
struct ScenarioEffects {
  bool slip{false};
  double slip_fraction{0}, slip_left_extra{0}, slip_start_s{0}, slip_end_s{0};
  bool encoder_noise{false};
  double encoder_noise_counts_std{0};
  double latency_s{0};            // actuation delay, quantised to the motor drivers' inner period
  double wheel_radius_factor{1};  // true radius / the profile's
};

/// Checks names and parameters (std::invalid_argument naming the scenario and parameter: unknown
/// scenario or parameter, out of range, a scenario given twice) and merges them.
ScenarioEffects scenario_effects(const std::vector<ScenarioChoice>& scenarios);

/// The scenario's parameters after defaults (throws like scenario_effects).
ControllerParameters resolved_scenario_parameters(const ScenarioChoice& scenario);

/// "slip fraction=0.2 start_s=20 end_s=40 left_extra=0" for humans and logs.
std::string describe_scenario(const ScenarioChoice& scenario);

/// The wheel-level robot (RobotBody at the inner rate, odometry from its encoder readings) with the
/// scenarios' effects. `nominal` is the robot the controller believes in.
class ScenarioPlant final : public Plant {
 public:
  /// Throws std::invalid_argument if the latency needs more than kMaxPendingCommands queued commands
  /// at the first advance() (delay_s / Ts too large).
  ScenarioPlant(const RobotProfile& nominal, const ScenarioEffects& effects, std::uint64_t seed);
  void reset(const Pose& pose) override;
  void advance(const BodyVelocity& command, double dt_s) override;
  Pose measured_pose() const override { return odometry_.pose(); }
  Pose true_pose() const override { return body_.true_pose(); }
  WheelSpeeds measured_wheel_speeds() const override { return measured_wheels_; }
  bool saturated() const override { return saturated_; }
  /// The profile of the simulated (true) robot.
  const RobotProfile& true_profile() const { return body_.profile(); }
  static constexpr std::size_t kMaxPendingCommands = 1024;

 private:
  struct Pending {
    double apply_at_s{0};
    WheelSpeeds setpoint_radps{};  // left, right [rad/s] at the wheel (in the WheelSpeeds fields)
  };
  RobotProfile nominal_;
  ScenarioEffects effects_;
  RobotBody body_;
  ArcOdometry odometry_;
  std::array<Pending, kMaxPendingCommands> queue_{};
  std::size_t head_{0}, size_{0};
  WheelSpeeds active_radps_{};  // the setpoints the drivers hold now
  WheelSpeeds measured_wheels_{};
  bool saturated_{false};
};

}  // namespace ts::core
