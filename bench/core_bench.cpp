// Core benchmarks: ideal-plant control steps per second, robot-plant simulated
// seconds per second, full paper-square runs per second.
#include <benchmark/benchmark.h>

#include "trackstation/core/runner.hpp"
#include "trackstation/fixtures/paper_paths.hpp"

namespace {
using namespace ts::core;

/// One control step on the ideal plant: tracking error, gains, law, exact integration.
template <typename Mode>
void BM_IdealControlStep(benchmark::State& state) {
  LinearTrackingController controller{Mode{}};
  IdealPlant plant(DriveGeometry{});
  plant.reset(Pose{0.0, -0.5, 0.0});
  ReferenceSample ref{0.0, 0.0, 0.0, 0.0, 0.1, 0.0};
  for (auto _ : state) {
    const ControlOutput out = controller.step(ref, plant.measured_pose(), 0.1);
    plant.advance(out.command, 0.1);
    ref.t_s += 0.1;
    ref.x_m += 0.01;
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_IdealControlStep<FixedGains>)->Name("IdealControlStep/fixed");
BENCHMARK(BM_IdealControlStep<ScheduledGains>)->Name("IdealControlStep/scheduled");

/// The wheel-level robot plant: one control period (100 inner steps at 1 kHz) per iteration.
void BM_RobotPlantSimulatedSeconds(benchmark::State& state) {
  RobotPlant plant(RobotProfile{}, 1);
  plant.reset(Pose{});
  for (auto _ : state) {
    plant.advance(BodyVelocity{0.2, 0.3}, 0.1);
    benchmark::DoNotOptimize(plant.measured_pose());
  }
  state.counters["simulated_s_per_s"] =
      benchmark::Counter(0.1 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RobotPlantSimulatedSeconds);

/// A whole paper-square run (801 samples) including recording the result.
void BM_PaperSquareRun(benchmark::State& state) {
  const Trajectory t = ts::core::testing::paper_square();
  const bool robot = state.range(0) == 1;
  for (auto _ : state) {
    LinearTrackingController controller(FixedGains{});
    IdealPlant ideal(DriveGeometry{});
    RobotPlant real(RobotProfile{}, 1);
    Plant& plant = robot ? static_cast<Plant&>(real) : ideal;
    RunResult r = run_closed_loop(t, controller, plant, *t.robot_initial, DriveGeometry{});
    benchmark::DoNotOptimize(r.samples.data());
  }
  state.SetLabel(robot ? "robot plant" : "ideal plant");
  state.counters["runs_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PaperSquareRun)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
