#pragma once
// The report of one run (docs/cli.md, `trackstation report`), and the pieces every command that
// writes a run's numbers shares:
//  - the metrics JSON (`simulate --metrics` and the report's metrics.json: same keys, same bytes
//    for the same data),
//  - the run CSV (`simulate --csv`, `export --csv`),
//  - `--fail-if "METRIC>VALUE"` thresholds on the run-level metrics.
//
// Thread: write_report and render_report renders plots (QWidgets): GUI thread, QApplication
// constructed (offscreen is fine). The JSON, CSV and threshold functions are plain C++ and
// thread-safe.

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "trackstation/core/metrics.hpp"
#include "trackstation/core/runner.hpp"
#include "trackstation/formats/json_writer.hpp"
#include "trackstation/ui/run_plots.hpp"

namespace ts::ui {

// ---------------------------------------------------------------------------------------------
// Metrics JSON.

/// One metrics object (run or segment), keys in the documented order (docs/cli.md, Metrics).
void write_metrics_object(formats::JsonWriter& json, const core::SegmentMetrics& metrics);

/// The whole document: {"format": "trackstation.metrics", "version": 1, "settings": {...},
/// "run": {...}, "segments": [...]}. `write_settings` writes the settings value (an object);
/// it is called once. Same inputs => same bytes.
std::string metrics_json(const core::RunMetrics& metrics,
                         const std::function<void(formats::JsonWriter&)>& write_settings);

/// metrics_json with settings {key: value, ...} of strings, in the given order.
std::string metrics_json(const core::RunMetrics& metrics,
                         const std::vector<std::pair<std::string, std::string>>& settings);

// ---------------------------------------------------------------------------------------------
// Run CSV.

/// The `simulate` CSV header (no newline). The first 14 columns are the CLI contract.
inline constexpr const char* kRunCsvHeader =
    "t,x_ref,y_ref,theta_ref,v_ref,omega_ref,x,y,theta,v,omega,e1,e2,e3,"
    "v_meas,omega_meas,wheel_left_cmd,wheel_right_cmd,wheel_left_meas,wheel_right_meas,"
    "x_true,y_true,theta_true,k1,k2,k3,saturated";

/// The header line, then one row per sample; numbers with %.17g (locale independent),
/// `saturated` 0 or 1. With nan_as_empty a NaN (a column the source did not record, e.g. ground
/// truth in a robot's telemetry) is an empty cell instead of "nan".
std::string run_csv(std::span<const core::RunSample> samples, bool nan_as_empty = false);

// ---------------------------------------------------------------------------------------------
// --fail-if thresholds.

/// The run-level numeric metric keys of metrics.json ("samples", "rms_position_error_m", ...),
/// in document order.
const std::vector<std::string>& metric_keys();

/// The value of `key` in `metrics`; empty for an unknown key. settling_time_s of a run that
/// never settled is +infinity (it crosses every "settling_time_s>..." threshold).
std::optional<double> metric_value(const core::SegmentMetrics& metrics, std::string_view key);

enum class Comparison { kGreater, kGreaterEqual, kLess, kLessEqual };

struct Threshold {
  std::string metric;  // one of metric_keys()
  Comparison comparison{Comparison::kGreater};
  double value{0};
  std::string text;  // as given, e.g. "rms_position_error_m>0.05"
};

/// Parses "METRIC>VALUE" (operators > >= < <=; spaces around the parts allowed; VALUE a finite
/// number with '.' as the decimal separator). Throws std::invalid_argument with a one-line reason
/// naming the text (and the known keys for an unknown metric).
Threshold parse_threshold(std::string_view text);

struct ThresholdResult {
  Threshold threshold;
  double actual{0};
  bool crossed{false};  // the comparison holds (a NaN metric counts as crossed)
};

/// Evaluates every threshold against the run-level metrics, in the given order.
std::vector<ThresholdResult> evaluate_thresholds(const std::vector<Threshold>& thresholds,
                                                 const core::SegmentMetrics& run);
/// The crossed ones only.
std::vector<ThresholdResult> crossed_thresholds(const std::vector<Threshold>& thresholds,
                                                const core::SegmentMetrics& run);

// ---------------------------------------------------------------------------------------------
// The report.

struct ReportEvent {
  double t_s{0};
  std::string kind;  // "connect", "upload", "start", "link_lost", ...
  std::string text;
};

struct ReportData {
  std::string title;  // "paper_square": the page's heading
  /// Header rows in order: app and firmware versions, profile, gain mode and gains, trajectory
  /// name and hash, seed, ... Also the "settings" object of metrics.json (strings).
  std::vector<std::pair<std::string, std::string>> header;
  RunPlotData run;  // the plots' columns and the segment spans (make_run_plot_data)
  core::RunMetrics metrics;
  std::vector<ReportEvent> events;
  LinkPlotData link;  // the link plot is drawn when link.has_data()
  /// Evaluated --fail-if thresholds, shown on the page when not empty.
  std::vector<ThresholdResult> thresholds;
};

/// Everything write_report writes, rendered in memory, in this order: xy, velocities, errors,
/// link (when present) as .png and .svg, metrics.json, report.html.
std::vector<RenderedImage> render_report(const ReportData& data, int width_px = 1000, int height_px = 700);

/// The self-contained page: inline CSS, the PNGs embedded as data: URIs, no external links.
/// `images` are the rendered plots (only the .png entries are used).
std::string report_html(const ReportData& data, const std::vector<RenderedImage>& images);

/// render_report, then every file written into `dir` (created if missing) through QSaveFile.
/// Returns the paths written. Throws std::runtime_error naming the file on a write failure.
std::vector<std::string> write_report(const ReportData& data, const std::string& dir, int width_px = 1000,
                                      int height_px = 700);

}  // namespace ts::ui
