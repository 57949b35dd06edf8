// ts_sweep_bench: the sweep benchmark: a 50 x 50 grid of the linear law's scheduled
// gains (zeta 0.05..2.5, g 1..50) on the paper square (80 s, 801 samples) on the robot plant
// (wheel drives at 1 kHz, odometry), run with core::run_sweep on 1, 2, ... threads. Reports runs/s,
// runs/s per thread and the speed-up over one thread, and checks the results are identical for every
// thread count. Plain executable (each sweep runs once and takes tens of seconds).
//
//   ts_sweep_bench [GRID] [MAX_THREADS]   (defaults: 50 and std::thread::hardware_concurrency())

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "trackstation/core/sweep.hpp"
#include "trackstation/fixtures/paper_paths.hpp"

int main(int argc, char** argv) {
  using namespace ts::core;
  const int grid = argc > 1 ? std::atoi(argv[1]) : 50;
  const unsigned max_threads = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2]))
                                        : std::max(1u, std::thread::hardware_concurrency());
  if (grid < 2 || max_threads < 1) {
    std::fprintf(stderr, "usage: ts_sweep_bench [GRID >= 2] [MAX_THREADS >= 1]\n");
    return 2;
  }
  ExperimentSetup setup;
  setup.trajectory = testing::paper_square();
  setup.initial = *setup.trajectory.robot_initial;
  setup.plant = PlantKind::kRobot;
  SweepSpec spec;
  spec.controller = "linear";
  spec.axes = {{"zeta", 0.05, 0.05 * grid, 0.05}, {"g", 1.0, 1.0 * grid, 1.0}};
  std::printf("sweep: %d x %d = %d runs of the paper square (%zu samples) on the robot plant, %u core(s)\n",
              grid, grid, grid * grid, setup.trajectory.samples.size(), std::thread::hardware_concurrency());
  double runs_per_s_1 = 0;
  SweepResult first;
  for (unsigned threads = 1; threads <= max_threads; ++threads) {
    const auto t0 = std::chrono::steady_clock::now();
    SweepResult r = run_sweep(setup, spec, threads);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rate = static_cast<double>(r.runs()) / s;
    if (threads == 1) {
      runs_per_s_1 = rate;
      first = r;
    }
    bool same = r.points.size() == first.points.size();
    for (std::size_t i = 0; same && i < r.points.size(); ++i)
      same = r.points[i].value == first.points[i].value;
    std::printf(
        "threads %u: %zu runs in %.2f s: %.1f runs/s, %.1f runs/s per thread, speed-up %.2f; best %s = %.5g "
        "at zeta %.3g, g %.3g; results %s\n",
        threads, r.runs(), s, rate, rate / threads, rate / runs_per_s_1, spec.metric.c_str(),
        r.points[*r.best].value, r.points[*r.best].parameters.at("zeta"),
        r.points[*r.best].parameters.at("g"), same ? "identical to 1 thread" : "DIFFERENT from 1 thread");
    if (!same) return 1;
  }
  return 0;
}
