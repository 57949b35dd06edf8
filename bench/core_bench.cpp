// Core benchmarks: ideal-plant control steps per second, robot-plant simulated
// seconds per second, full paper-square runs per second.
#include <benchmark/benchmark.h>

#include "trackstation/core/runner.hpp"
#include "trackstation/fixtures/paper_paths.hpp"

namespace {
using namespace ts::core;

/// One control step on the ideal plant: tracking error, gains, law, exact integration, as
/// run_closed_loop steps the paper square (its 801 reference samples in turn, the plant put back at
/// the start after each lap), without the recording. A reference held on one straight line for
/// millions of steps would let the errors, the heading and y decay into subnormal numbers (1e-322
/// after 1e5 steps), and the benchmark would time the FPU's subnormal assists instead of the step.
template <typename Mode>
void BM_IdealControlStep(benchmark::State& state) {
  const Trajectory t = ts::core::testing::paper_square();
  LinearTrackingController controller{Mode{}};
  IdealPlant plant(DriveGeometry{});
  plant.reset(*t.robot_initial);
  std::size_t k = 0;
  for (auto _ : state) {
    const ReferenceSample& ref = t.samples[k];
    const ControlOutput out = controller.step(ref, plant.measured_pose(), t.sample_time_s);
    if (++k < t.samples.size()) {
      plant.advance(out.command, t.samples[k].t_s - ref.t_s);
    } else {
      k = 0;
      plant.reset(*t.robot_initial);
    }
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
