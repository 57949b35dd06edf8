// ts_ui_bench: the GUI's live plots with one hour of 100 Hz telemetry (360,000 samples of the paper
// square, lap after lap) on the offscreen platform: the cost of append() per sample, of a replot of
// the whole hour, of a zoomed replot, and of a live frame in follow mode. Google Benchmark; see
// docs/performance.md for the command and the numbers.
//
// A replot here is what the UI timer does: decimate every time series to the plot's pixel width,
// extend the reduced XY path, lay out and draw the three QCustomPlots into their buffers. The
// final blit to the screen (a paint event) is not included.
#include <benchmark/benchmark.h>

#include <QApplication>
#include <memory>
#include <vector>

#include <qcustomplot.h>

#include "trackstation/fixtures/square_run.hpp"
#include "trackstation/ui/live_plots.hpp"

namespace {

using ts::ui::LivePlots;

constexpr double kHour_s = 3600.0;

const ts::ui::testing::SquareRun& lap() {
  static const ts::ui::testing::SquareRun run = ts::ui::testing::square_run();
  return run;
}

const std::vector<ts::link::TelemetrySample>& hour() {
  static const std::vector<ts::link::TelemetrySample> samples = ts::ui::testing::long_run(lap(), kHour_s);
  return samples;
}

/// A shown 1600 x 900 LivePlots with the reference and an hour of telemetry, drawn once.
std::unique_ptr<LivePlots> loaded_plots(bool follow) {
  auto plots = std::make_unique<LivePlots>();
  plots->resize(1600, 900);
  plots->set_reference(lap().trajectory);
  plots->set_follow(follow);
  plots->show();
  QApplication::processEvents();
  plots->append_many(hour());
  plots->replot_now();
  return plots;
}

// append(): the acquisition side's whole cost (no drawing happens here), per sample.
void BM_AppendPerSample(benchmark::State& state) {
  LivePlots plots;
  const auto& samples = hour();
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == samples.size()) {
      state.PauseTiming();
      plots.clear();
      i = 0;
      state.ResumeTiming();
    }
    plots.append(samples[i++]);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AppendPerSample);

// Opening an hour-long log: append_many of 360,000 samples and the first replot (the XY path is
// reduced from scratch).
void BM_LoadHourAndFirstReplot(benchmark::State& state) {
  for (auto _ : state) {
    state.PauseTiming();
    auto plots = std::make_unique<LivePlots>();
    plots->resize(1600, 900);
    plots->set_reference(lap().trajectory);
    plots->set_follow(false);
    plots->show();
    QApplication::processEvents();
    state.ResumeTiming();
    plots->append_many(hour());
    plots->replot_now();
    state.PauseTiming();
    plots.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(hour().size()));
}
BENCHMARK(BM_LoadHourAndFirstReplot)->Unit(benchmark::kMillisecond)->Iterations(3);

// The whole hour on screen: all three plots decimated and drawn.
void BM_ReplotWholeHour(benchmark::State& state) {
  auto plots = loaded_plots(false);
  for (auto _ : state) plots->replot_all();
  state.counters["points_e2"] = plots->plot("errors")->graph(1)->dataCount();
}
BENCHMARK(BM_ReplotWholeHour)->Unit(benchmark::kMillisecond);

// Drawing alone (QCustomPlot::replot of one plot, data as the last refresh left it): where a
// replot's time goes. 0: xy, 1: velocity, 2: errors.
void BM_DrawOnly(benchmark::State& state) {
  auto plots = loaded_plots(false);
  const char* names[] = {"xy", "velocity", "errors"};
  QCustomPlot* plot = plots->plot(names[state.range(0)]);
  for (auto _ : state) plot->replot();
  state.SetLabel(names[state.range(0)]);
}
BENCHMARK(BM_DrawOnly)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// A 60 s window in the middle of the hour (as after a wheel zoom), the XY path still whole.
void BM_ReplotZoomed60s(benchmark::State& state) {
  auto plots = loaded_plots(false);
  plots->plot("velocity")->axisRect(0)->axis(QCPAxis::atBottom)->setRange(1800.0, 1860.0);  // as the user
  plots->replot_now();
  for (auto _ : state) plots->replot_all();
}
BENCHMARK(BM_ReplotZoomed60s)->Unit(benchmark::kMillisecond);

// A live frame after an hour: three new samples (100 Hz at a 30 Hz timer), follow mode with a
// 30 s window, replot of what changed (everything: the time axes moved, the path grew).
void BM_LiveFrameFollowAfterAnHour(benchmark::State& state) {
  auto plots = loaded_plots(true);
  ts::link::TelemetrySample s = hour().back();
  std::size_t k = 0;
  for (auto _ : state) {
    for (int j = 0; j < 3; ++j) {
      s = lap().telemetry[k++ % lap().telemetry.size()];
      s.t_ms = static_cast<std::uint32_t>(kHour_s * 1000.0) + static_cast<std::uint32_t>(k * 10);
      plots->append(s);
    }
    plots->replot_now();
  }
}
BENCHMARK(BM_LiveFrameFollowAfterAnHour)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
