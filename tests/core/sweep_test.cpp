// Sweeps: the same result for any thread count, grid order and best point, refinement,
// random search from its seed, errors; and the comparison metrics on the ground truth.
#include <gtest/gtest.h>

#include <cmath>

#include "trackstation/core/sweep.hpp"
#include "trackstation/fixtures/paper_paths.hpp"

namespace ts::core {
namespace {

ExperimentSetup short_arcs() {
  ExperimentSetup s;
  ArcSequence seq{{0, 0, -0.2}, 0.2, {{6, 0.025}, {12, 0.30}}};
  s.trajectory = sample_segments(to_segment_path(seq), 0.1);
  s.initial = Pose{0, -0.3, 0};
  s.plant = PlantKind::kRobot;
  s.scenarios = {{"encoder-noise", {{"std_counts", 20}}}};
  s.seed = 5;
  return s;
}

void expect_same(const SweepResult& a, const SweepResult& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].parameters, b.points[i].parameters) << i;
    EXPECT_EQ(a.points[i].ok, b.points[i].ok) << i;
    EXPECT_EQ(a.points[i].value, b.points[i].value) << i;  // bit for bit
    EXPECT_EQ(a.points[i].metrics.control_effort_mps, b.points[i].metrics.control_effort_mps) << i;
  }
  EXPECT_EQ(a.best, b.best);
}

TEST(Sweep, SameResultForAnyThreadCount) {
  const ExperimentSetup setup = short_arcs();
  SweepSpec spec;
  spec.controller = "linear";
  spec.axes = {{"zeta", 0.2, 0.8, 0.2}, {"g", 10, 40, 10}};
  spec.refine_rounds = 1;
  const SweepResult one = run_sweep(setup, spec, 1);
  const SweepResult two = run_sweep(setup, spec, 2);
  const SweepResult five = run_sweep(setup, spec, 5);
  expect_same(one, two);
  expect_same(one, five);
  EXPECT_EQ(one.points.front().round, 0);
  EXPECT_GT(one.points.size(), 16u);  // 4 x 4 grid plus a refinement round
  EXPECT_EQ(one.points.back().round, 1);
}

TEST(Sweep, GridOrderAndBestPoint) {
  const ExperimentSetup setup = short_arcs();
  SweepSpec spec;
  spec.controller = "kanayama";
  spec.axes = {{"kx", 0.5, 1.5, 0.5}, {"ky", 10, 30, 20}};
  const SweepResult r = run_sweep(setup, spec, 2);
  ASSERT_EQ(r.points.size(), 6u);
  // The first axis varies slowest.
  EXPECT_EQ(r.points[0].parameters, (ControllerParameters{{"kx", 0.5}, {"ky", 10}}));
  EXPECT_EQ(r.points[1].parameters, (ControllerParameters{{"kx", 0.5}, {"ky", 30}}));
  EXPECT_EQ(r.points[2].parameters, (ControllerParameters{{"kx", 1.0}, {"ky", 10}}));
  ASSERT_TRUE(r.best);
  for (const SweepPoint& p : r.points) {
    ASSERT_TRUE(p.ok) << p.error;
    EXPECT_GE(p.value, r.points[*r.best].value);
    EXPECT_EQ(p.value, p.metrics.rms_position_error_m);
  }
  // The best point re-run on its own gives the same metric.
  ControllerParameters all = r.points[*r.best].parameters;
  const auto c = make_controller("kanayama", all);
  EXPECT_EQ(comparison_metrics(run_experiment(setup, *c), setup).rms_position_error_m,
            r.points[*r.best].value);
}

TEST(Sweep, RandomSearchIsDrawnFromItsSeed) {
  const ExperimentSetup setup = short_arcs();
  SweepSpec spec;
  spec.controller = "periodic";
  spec.axes = {{"ks", 0.2, 2.0, 0}};
  spec.search = SweepSearch::kRandom;
  spec.random_samples = 6;
  spec.search_seed = 42;
  const SweepResult a = run_sweep(setup, spec, 1), b = run_sweep(setup, spec, 2);
  expect_same(a, b);
  for (const SweepPoint& p : a.points) {
    EXPECT_GE(p.parameters.at("ks"), 0.2);
    EXPECT_LT(p.parameters.at("ks"), 2.0);
  }
  spec.search_seed = 43;
  const SweepResult c = run_sweep(setup, spec, 2);
  EXPECT_NE(a.points[0].parameters, c.points[0].parameters);
}

TEST(Sweep, OutOfRangePointsFailAloneAndProgressCountsEveryPoint) {
  const ExperimentSetup setup = short_arcs();
  SweepSpec spec;
  spec.controller = "kanayama";
  spec.axes = {{"kx", 0.0, 1.0, 0.5}};  // kx = 0 is out of range (> 0)
  std::size_t calls = 0, last_total = 0;
  const SweepResult r = run_sweep(setup, spec, 2, [&](std::size_t, std::size_t total) {
    ++calls;
    last_total = total;
  });
  ASSERT_EQ(r.points.size(), 3u);
  EXPECT_FALSE(r.points[0].ok);
  EXPECT_EQ(r.points[0].error, "controller kanayama: parameter kx = 0: must be > 0 and <= 1e+06");
  EXPECT_TRUE(r.points[1].ok);
  EXPECT_EQ(calls, 3u);
  EXPECT_EQ(last_total, 3u);
}

TEST(Sweep, SpecErrors) {
  SweepSpec spec;
  spec.controller = "kanayama";
  spec.axes = {{"k1", 0, 1, 0.5}};
  EXPECT_THROW(check_sweep(spec), std::invalid_argument);
  spec.axes = {{"kx", 1, 0, 0.5}};
  EXPECT_THROW(check_sweep(spec), std::invalid_argument);
  spec.axes = {{"kx", 0, 1, 0}};
  EXPECT_THROW(check_sweep(spec), std::invalid_argument);
  spec.axes = {{"kx", 0, 1, 0.5}};
  spec.metric = "speed";
  EXPECT_THROW(check_sweep(spec), std::invalid_argument);
  EXPECT_EQ(axis_values({"kx", 0, 1, 0.25}), (std::vector<double>{0, 0.25, 0.5, 0.75, 1.0}));
  EXPECT_EQ(axis_values({"kx", 0.1, 0.3, 0.1}).size(), 3u);  // TO reached despite rounding
}

TEST(SweepShard, EveryPointHasExactlyOneOwner) {
  for (std::size_t count = 1; count <= 7; ++count) {
    for (std::size_t point = 0; point < 50; ++point) {
      std::size_t owners = 0;
      for (std::size_t k = 0; k < count; ++k) owners += shard_owns({k, count}, point) ? 1 : 0;
      EXPECT_EQ(owners, 1u) << point << " of " << count;
    }
  }
  EXPECT_TRUE(shard_owns({1, 3}, 4));  // every third point from 1: 1, 4, 7, ...
  EXPECT_FALSE(shard_owns({1, 3}, 5));
  EXPECT_TRUE(shard_owns({0, 1}, 12345));
  EXPECT_THROW((void)shard_owns({3, 3}, 0), std::invalid_argument);
  EXPECT_THROW((void)shard_owns({0, 0}, 0), std::invalid_argument);
}

TEST(SweepShard, ShardsTogetherRunTheSweepsPointsWithItsResults) {
  const ExperimentSetup setup = short_arcs();
  SweepSpec spec;
  spec.controller = "kanayama";
  spec.axes = {{"kx", 0.5, 1.5, 0.5}, {"ky", 10, 30, 10}};
  spec.search = SweepSearch::kRandom;
  spec.random_samples = 7;
  const SweepResult whole = run_sweep(setup, spec, 2);
  ASSERT_EQ(whole.points.size(), 7u);
  std::vector<int> runs(7, 0);
  for (std::size_t k = 0; k < 3; ++k) {
    spec.shard = {k, 3};
    const SweepResult part = run_sweep(setup, spec, 1);
    EXPECT_EQ(part.sweep_points, 7u);
    EXPECT_EQ(part.points.size(), k == 0 ? 3u : 2u);  // 0, 3, 6 / 1, 4 / 2, 5
    for (const SweepPoint& p : part.points) {
      ASSERT_LT(p.index, 7u);
      EXPECT_TRUE(shard_owns(spec.shard, p.index));
      const SweepPoint& w = whole.points[p.index];
      EXPECT_EQ(w.index, p.index);
      EXPECT_EQ(p.parameters, w.parameters) << p.index;
      EXPECT_EQ(p.value, w.value) << p.index;  // the same seed: bit for bit
      EXPECT_EQ(p.metrics.control_effort_mps, w.metrics.control_effort_mps) << p.index;
      ++runs[p.index];
    }
  }
  EXPECT_EQ(runs, std::vector<int>(7, 1));  // each point run by exactly one shard
  spec.shard = {1, 3};
  spec.search = SweepSearch::kGrid;
  spec.refine_rounds = 1;
  EXPECT_THROW(check_sweep(spec), std::invalid_argument);  // refinement needs the global best
  spec.refine_rounds = 0;
  spec.shard = {3, 3};
  EXPECT_THROW(check_sweep(spec), std::invalid_argument);
}

TEST(ComparisonMetrics, MeasureTheGroundTruth) {
  ExperimentSetup setup;
  setup.trajectory = testing::paper_square();
  setup.initial = *setup.trajectory.robot_initial;
  setup.scenarios = {{"wrong-wheel-radius", {{"factor", 1.05}}}};
  const auto c = make_controller("linear");
  const RunResult r = run_experiment(setup, *c);
  const ComparisonMetrics m = comparison_metrics(r, setup);
  const RunMetrics odometry = compute_metrics(r, 0.1, RobotLimits{});
  EXPECT_LT(odometry.run.final_position_error_m, 0.01);  // what the controller believes
  EXPECT_GT(m.final_position_error_m, 0.05);             // what happened
  EXPECT_EQ(m.max_position_error_m, metric_value(m, "max_position_error_m"));
  EXPECT_GT(m.control_effort_mps, 0);
  EXPECT_THROW(metric_value(m, "nope"), std::invalid_argument);
}

}  // namespace
}  // namespace ts::core
