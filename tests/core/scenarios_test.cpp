// Robustness scenarios: ScenarioPlant equals RobotPlant without effects, and each effect
// does what its documentation says.
#include <gtest/gtest.h>

#include <cmath>

#include "trackstation/core/controller_registry.hpp"
#include "trackstation/core/metrics.hpp"
#include "trackstation/core/runner.hpp"
#include "trackstation/core/scenarios.hpp"
#include "trackstation/fixtures/paper_paths.hpp"

namespace ts::core {
namespace {

RunResult run_on(Plant& plant, const Trajectory& t, const std::string& law = "linear") {
  auto c = make_controller(law);
  return run_closed_loop(t, *c, plant, *t.robot_initial, DriveGeometry{});
}

TEST(ScenarioPlant, WithoutEffectsEqualsRobotPlantBitForBit) {
  const Trajectory t = testing::paper_square();
  RobotProfile profile;
  profile.disturbances.encoder_noise_counts_std = 3;  // the profile's own disturbances are kept
  RobotPlant robot(profile, 9);
  ScenarioPlant scenario(profile, scenario_effects({}), 9);
  const RunResult a = run_on(robot, t), b = run_on(scenario, t);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    ASSERT_EQ(a.samples[k].pose.x_m, b.samples[k].pose.x_m) << k;
    ASSERT_EQ(a.samples[k].true_pose.theta_rad, b.samples[k].true_pose.theta_rad) << k;
    ASSERT_EQ(a.samples[k].wheel_measured.left_mps, b.samples[k].wheel_measured.left_mps) << k;
  }
}

TEST(ScenarioPlant, SlipActsInItsWindowOnly) {
  const Trajectory t = testing::paper_square();
  RobotPlant robot(RobotProfile{}, 1);
  ScenarioPlant slip(RobotProfile{},
                     scenario_effects({{"slip", {{"fraction", 0.3}, {"start_s", 25}, {"end_s", 35}}}}), 1);
  const RunResult a = run_on(robot, t), b = run_on(slip, t);
  // Before 25 s identical; odometry (what the controller sees) cannot see slip, the truth drifts.
  EXPECT_EQ(a.samples[240].true_pose.x_m, b.samples[240].true_pose.x_m);
  const auto drift = [](const RunSample& s) {
    return std::hypot(s.pose.x_m - s.true_pose.x_m, s.pose.y_m - s.true_pose.y_m);
  };
  EXPECT_LT(drift(a.samples[350]), 1e-3);
  EXPECT_GT(drift(b.samples[350]), 0.05);  // 30 % of ~0.1 m/s for 10 s
  // After the window the gap between odometry and truth stays what it was at its end.
  EXPECT_NEAR(drift(b.samples[400]), drift(b.samples[360]), 0.01);
}

TEST(ScenarioPlant, EncoderNoiseReachesTheOdometryOnly) {
  const Trajectory t = testing::paper_arcs();
  ScenarioPlant clean(RobotProfile{}, scenario_effects({}), 4);
  ScenarioPlant noisy(RobotProfile{}, scenario_effects({{"encoder-noise", {{"std_counts", 2000}}}}), 4);
  const RunResult a = run_on(clean, t), b = run_on(noisy, t);
  double worst = 0;
  for (std::size_t k = 0; k < a.samples.size(); ++k)
    worst = std::max(worst,
                     std::abs(a.samples[k].wheel_measured.left_mps - b.samples[k].wheel_measured.left_mps));
  // 2000 counts of read noise on both ends of an interval: ~ 2000 * sqrt(2) * 8.4 um / 0.1 s.
  EXPECT_GT(worst, 0.05);
}

TEST(ScenarioPlant, LatencyDelaysTheCommandByDelaySeconds) {
  // From rest, a constant command: the wheels start moving delay_s later.
  const RobotProfile profile;
  ScenarioPlant now(profile, scenario_effects({}), 1);
  ScenarioPlant late(profile, scenario_effects({{"latency", {{"delay_s", 0.05}}}}), 1);
  now.reset({});
  late.reset({});
  now.advance({0.2, 0}, 0.1);
  late.advance({0.2, 0}, 0.1);
  const double moved_now = now.true_pose().x_m, moved_late = late.true_pose().x_m;
  EXPECT_GT(moved_now, 0);
  EXPECT_GT(moved_late, 0);
  EXPECT_LT(moved_late, 0.6 * moved_now);
  // A delay of a whole sample: nothing in the first sample, then the first command.
  ScenarioPlant one(profile, scenario_effects({{"latency", {{"delay_s", 0.1}}}}), 1);
  one.reset({});
  one.advance({0.2, 0}, 0.1);
  EXPECT_EQ(one.true_pose().x_m, 0.0);
  one.advance({0.0, 0}, 0.1);
  EXPECT_NEAR(one.true_pose().x_m, moved_now, 1e-12);  // the delayed first command, exactly
}

TEST(ScenarioPlant, WrongWheelRadiusScalesTheTrueTravel) {
  const RobotProfile profile;
  ScenarioPlant nominal(profile, scenario_effects({}), 1);
  ScenarioPlant larger(profile, scenario_effects({{"wrong-wheel-radius", {{"factor", 1.05}}}}), 1);
  nominal.reset({});
  larger.reset({});
  for (int i = 0; i < 30; ++i) {
    nominal.advance({0.2, 0}, 0.1);
    larger.advance({0.2, 0}, 0.1);
  }
  EXPECT_NEAR(larger.true_pose().x_m / nominal.true_pose().x_m, 1.05, 1e-9);
  // Odometry counts the same angle with the nominal radius: it sees the nominal travel.
  EXPECT_NEAR(larger.measured_pose().x_m, nominal.measured_pose().x_m, 1e-4);
}

TEST(Scenarios, NamesAndErrors) {
  EXPECT_EQ(scenario_names(),
            (std::vector<std::string>{"slip", "encoder-noise", "latency", "wrong-wheel-radius"}));
  const auto error_of = [](const std::vector<ScenarioChoice>& s) {
    try {
      (void)scenario_effects(s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of({{"ice", {}}}),
            "unknown scenario 'ice' (known: slip, encoder-noise, latency, wrong-wheel-radius)");
  EXPECT_EQ(error_of({{"slip", {{"frac", 1}}}}),
            "scenario slip: unknown parameter 'frac' (parameters: fraction, left_extra, start_s, end_s)");
  EXPECT_EQ(error_of({{"slip", {{"fraction", 1.5}}}}),
            "scenario slip: parameter fraction = 1.5: must be >= 0 and <= 1");
  EXPECT_EQ(error_of({{"slip", {{"start_s", 50}}}}), "scenario slip: end_s (40) must be after start_s (50)");
  EXPECT_EQ(error_of({{"latency", {}}, {"latency", {}}}), "scenario latency given twice");
  EXPECT_EQ(describe_scenario({"latency", {}}), "latency delay_s=0.05");
}

TEST(Scenarios, EveryLawStillConvergesUnderEachScenario) {
  // Each law with its defaults ends within 10 cm of the reference by its odometry on the arcs (slip
  // window 10..20 s, so there is time to recover); by the ground truth only where odometry sees the effect.
  for (const std::string& scenario : scenario_names()) {
    ControllerParameters p;
    if (scenario == "slip") p = {{"start_s", 10}, {"end_s", 20}};
    const ScenarioEffects e = scenario_effects({{scenario, p}});
    for (const std::string& law : controller_names()) {
      ScenarioPlant plant(RobotProfile{}, e, 1);
      const Trajectory t = testing::paper_arcs();
      const RunResult r = run_on(plant, t, law);
      RunResult truth = r;
      for (RunSample& s : truth.samples) s.pose = s.true_pose;
      const RunMetrics m = compute_metrics(r, 0.1, RobotLimits{});
      const RunMetrics mt = compute_metrics(truth, 0.1, RobotLimits{});
      EXPECT_LT(m.run.final_position_error_m, 0.1) << law << " under " << scenario;
      // Odometry cannot see slip or a wrong radius: the truth keeps the drift (docs/controllers.md).
      const bool hidden = scenario == "slip" || scenario == "wrong-wheel-radius";
      if (hidden) {
        EXPECT_GT(mt.run.final_position_error_m, 0.1) << law << " under " << scenario;
      } else {
        EXPECT_LT(mt.run.final_position_error_m, 0.1) << law << " under " << scenario;
      }
    }
  }
}

}  // namespace
}  // namespace ts::core
