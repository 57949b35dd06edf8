#include <gtest/gtest.h>

#include <cmath>

#include "trackstation/core/gain_design.hpp"
#include "trackstation/core/metrics.hpp"
#include "trackstation/core/runner.hpp"
#include "trackstation/fixtures/paper_paths.hpp"

namespace ts::core {
namespace {

struct Case {
  const char* path;
  const char* mode;
  const char* plant;
};

RunResult run(const Trajectory& t, const GainMode& mode, Plant& plant) {
  LinearTrackingController c(mode);
  return run_closed_loop(t, c, plant, *t.robot_initial, DriveGeometry{});
}

class PaperPaths : public ::testing::TestWithParam<Case> {};

TEST_P(PaperPaths, ConvergeFromTheOffsetStart) {
  const Case c = GetParam();
  const Trajectory t = std::string(c.path) == "square" ? testing::paper_square() : testing::paper_arcs();
  const GainMode mode = std::string(c.mode) == "fixed" ? GainMode{FixedGains{}} : GainMode{ScheduledGains{}};
  IdealPlant ideal(DriveGeometry{});
  RobotPlant robot(RobotProfile{}, 1);
  Plant& plant = std::string(c.plant) == "ideal" ? static_cast<Plant&>(ideal) : robot;
  const RunResult r = run(t, mode, plant);
  ASSERT_EQ(r.samples.size(), t.samples.size());
  const RunMetrics m = compute_metrics(r, t.sample_time_s, RobotLimits{});
  const double start_error = m.run.max_position_error_m;
  EXPECT_GE(start_error, 0.5 - 1e-9);  // the run starts 0.5 m off
  EXPECT_LT(m.run.final_position_error_m, 0.05);
  EXPECT_LT(m.run.final_abs_e3_rad, 0.1);
  // The last leg or arc ends with small errors whatever happened at its start.
  const SegmentMetrics& last = m.segments.back();
  EXPECT_LT(last.final_position_error_m, 0.05);
}

INSTANTIATE_TEST_SUITE_P(
    BothPathsBothModesBothPlants, PaperPaths,
    ::testing::Values(Case{"square", "fixed", "ideal"}, Case{"square", "scheduled", "ideal"},
                      Case{"arcs", "fixed", "ideal"}, Case{"arcs", "scheduled", "ideal"},
                      Case{"square", "fixed", "robot"}, Case{"square", "scheduled", "robot"},
                      Case{"arcs", "fixed", "robot"}, Case{"arcs", "scheduled", "robot"}),
    [](const ::testing::TestParamInfo<Case>& param_info) {
      const Case& c = param_info.param;
      return std::string(c.path) + "_" + c.mode + "_" + c.plant;
    });

TEST(ClosedLoop, FixedGainsSettleTheSquareCornersFasterThanScheduled) {
  // Table 1's fixed wn = 2 against Eq. 22's wn = 0.548 on the legs: the paper's slip made visible.
  IdealPlant a(DriveGeometry{}), b(DriveGeometry{});
  const Trajectory t = testing::paper_square();
  const RunMetrics fixed = compute_metrics(run(t, FixedGains{}, a), 0.1, RobotLimits{});
  const RunMetrics sched = compute_metrics(run(t, ScheduledGains{}, b), 0.1, RobotLimits{});
  EXPECT_LT(fixed.run.rms_position_error_m, sched.run.rms_position_error_m);
}

/// Small errors evolve as the corrected Eq. 15 predicts: de/dt = (A + B K) e.
TEST(ClosedLoop, SmallErrorDynamicsAgreeWithTheLinearisation) {
  const double v = 0.2, w = 0.3, ts = 0.001, duration = 10.0;
  SegmentPath path{{0, 0, 0}, {Arc{v, w, duration}}};
  Trajectory t = sample_segments(path, ts);
  const Pose start{0.0005, -0.001, 0.002};  // robot pose relative to the reference start
  LinearTrackingController c(FixedGains{});
  IdealPlant plant(DriveGeometry{});
  const RunResult r = run_closed_loop(t, c, plant, start, DriveGeometry{});

  const Eigen::Matrix3d M =
      closed_loop_matrix(linearised_error_model(v, w), feedback_matrix(Gains{0.8, 3.0, 0.8}, v));
  Eigen::Vector3d e(r.samples[0].control.error.e1_m, r.samples[0].control.error.e2_m,
                    r.samples[0].control.error.e3_rad);
  const double h = ts;
  double max_dev = 0, max_err = 0;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const auto& s = r.samples[k].control.error;
    const Eigen::Vector3d sim(s.e1_m, s.e2_m, s.e3_rad);
    max_dev = std::max(max_dev, (sim - e).norm());
    max_err = std::max(max_err, sim.norm());
    // RK4 step of the linear model.
    const Eigen::Vector3d k1 = M * e, k2 = M * (e + 0.5 * h * k1), k3 = M * (e + 0.5 * h * k2),
                          k4 = M * (e + h * k3);
    e += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_GT(max_err, 1e-3);
  EXPECT_LT(max_dev, 0.02 * max_err);  // within 2% of the error's size
}

/// The ideal plant's exact and Euler integrators converge to each other as Ts -> 0.
TEST(ClosedLoop, ExactAndEulerConvergeAsTsShrinks) {
  double previous = 1e9;
  for (double ts : {0.1, 0.01, 0.001}) {
    const CircleCurve circle(0, 0, 1.0, 0.3, 0.0, 20.0);
    const Trajectory t = sample_curve(circle, ts, DrivingDirection::kForward);
    LinearTrackingController c1(FixedGains{}), c2(FixedGains{});
    IdealPlant exact(DriveGeometry{}, Integrator::kExact), euler(DriveGeometry{}, Integrator::kEuler);
    const Pose start{1.0, -0.3, 1.2};
    const RunResult a = run_closed_loop(t, c1, exact, start, DriveGeometry{});
    const RunResult b = run_closed_loop(t, c2, euler, start, DriveGeometry{});
    double diff = 0;
    for (std::size_t k = 0; k < a.samples.size(); ++k)
      diff = std::max(diff, std::hypot(a.samples[k].pose.x_m - b.samples[k].pose.x_m,
                                       a.samples[k].pose.y_m - b.samples[k].pose.y_m));
    EXPECT_LT(diff, previous / 5.0) << "ts=" << ts;
    previous = diff;
  }
  EXPECT_LT(previous, 1e-3);
}

TEST(ClosedLoop, RunIsDeterministic) {
  RobotProfile p;
  p.disturbances.encoder_noise_counts_std = 3.0;
  RobotPlant a(p, 9), b(p, 9);
  const Trajectory t = testing::paper_arcs();
  const RunResult ra = run(t, ScheduledGains{}, a), rb = run(t, ScheduledGains{}, b);
  for (std::size_t k = 0; k < ra.samples.size(); ++k) {
    ASSERT_EQ(ra.samples[k].pose.x_m, rb.samples[k].pose.x_m);
    ASSERT_EQ(ra.samples[k].control.command.omega_radps, rb.samples[k].control.command.omega_radps);
  }
}

TEST(ClosedLoop, ReverseDrivingConverges) {
  const CircleCurve circle(0, 0, 1.0, 0.15, 0.0, 60.0);
  const Trajectory t = sample_curve(circle, 0.1, DrivingDirection::kReverse);
  LinearTrackingController c(ScheduledGains{0.7, 30.0});
  IdealPlant plant(DriveGeometry{});
  const Pose start{1.1, -0.1, t.samples[0].theta_rad + 0.1};
  const RunResult r = run_closed_loop(t, c, plant, start, DriveGeometry{});
  const RunMetrics m = compute_metrics(r, 0.1, RobotLimits{});
  EXPECT_LT(m.run.final_position_error_m, 0.01);
  EXPECT_LT(r.samples.back().control.command.v_mps, 0.0);
}

}  // namespace
}  // namespace ts::core
