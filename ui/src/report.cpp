#include "trackstation/ui/report.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <system_error>

namespace ts::ui {
namespace {

std::string g17(double value) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 17);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

/// For humans: 4 significant digits, locale independent ("0.01234", "80", "1.2e-05").
std::string human(double value) {
  if (std::isnan(value)) return "n/a";
  if (std::isinf(value)) return value > 0 ? "\u221e" : "-\u221e";
  if (value == 0.0) return "0";
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 4);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("?");
}

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

const char* comparison_text(Comparison c) {
  switch (c) {
    case Comparison::kGreater:
      return ">";
    case Comparison::kGreaterEqual:
      return ">=";
    case Comparison::kLess:
      return "<";
    case Comparison::kLessEqual:
      return "<=";
  }
  return "?";
}

}  // namespace

// ---------------------------------------------------------------------------------------------

void write_metrics_object(formats::JsonWriter& j, const core::SegmentMetrics& m) {
  j.begin_object();
  j.key("label").value(m.label);
  j.key("t_start_s").value(m.t_start_s);
  j.key("t_end_s").value(m.t_end_s);
  j.key("samples").value(static_cast<std::uint64_t>(m.samples));
  j.key("rms_position_error_m").value(m.rms_position_error_m);
  j.key("max_position_error_m").value(m.max_position_error_m);
  j.key("rms_abs_e3_rad").value(m.rms_abs_e3_rad);
  j.key("max_abs_e3_rad").value(m.max_abs_e3_rad);
  j.key("final_position_error_m").value(m.final_position_error_m);
  j.key("final_abs_e3_rad").value(m.final_abs_e3_rad);
  j.key("settling_time_s").optional(m.settling_time_s);
  j.key("max_abs_v_mps").value(m.max_abs_v_mps);
  j.key("max_abs_omega_radps").value(m.max_abs_omega_radps);
  j.key("max_abs_wheel_command_mps").value(m.max_abs_wheel_command_mps);
  j.key("max_abs_wheel_measured_mps").value(m.max_abs_wheel_measured_mps);
  j.key("saturated_time_s").value(m.saturated_time_s);
  j.end_object();
}

std::string metrics_json(const core::RunMetrics& metrics,
                         const std::function<void(formats::JsonWriter&)>& write_settings) {
  formats::JsonWriter j;
  j.begin_object();
  j.key("format").value("trackstation.metrics");
  j.key("version").value(1);
  j.key("settings");
  write_settings(j);
  j.key("run");
  write_metrics_object(j, metrics.run);
  j.key("segments").begin_array();
  for (const auto& m : metrics.segments) write_metrics_object(j, m);
  j.end_array();
  j.end_object();
  return j.str();
}

std::string metrics_json(const core::RunMetrics& metrics,
                         const std::vector<std::pair<std::string, std::string>>& settings) {
  return metrics_json(metrics, [&](formats::JsonWriter& j) {
    j.begin_object();
    for (const auto& [key, value] : settings) j.key(key).value(value);
    j.end_object();
  });
}

// ---------------------------------------------------------------------------------------------

std::string run_csv(std::span<const core::RunSample> samples, bool nan_as_empty) {
  std::string out = kRunCsvHeader;
  out += '\n';
  out.reserve(samples.size() * 27 * 24);
  for (const core::RunSample& s : samples) {
    const double row[] = {s.reference.t_s,
                          s.reference.x_m,
                          s.reference.y_m,
                          s.reference.theta_rad,
                          s.reference.v_mps,
                          s.reference.omega_radps,
                          s.pose.x_m,
                          s.pose.y_m,
                          s.pose.theta_rad,
                          s.control.command.v_mps,
                          s.control.command.omega_radps,
                          s.control.error.e1_m,
                          s.control.error.e2_m,
                          s.control.error.e3_rad,
                          s.measured.v_mps,
                          s.measured.omega_radps,
                          s.wheel_command.left_mps,
                          s.wheel_command.right_mps,
                          s.wheel_measured.left_mps,
                          s.wheel_measured.right_mps,
                          s.true_pose.x_m,
                          s.true_pose.y_m,
                          s.true_pose.theta_rad,
                          s.control.gains.k1,
                          s.control.gains.k2,
                          s.control.gains.k3};
    for (double v : row) {
      if (!(nan_as_empty && std::isnan(v))) out += g17(v);
      out += ',';
    }
    out += s.saturated ? '1' : '0';
    out += '\n';
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

const std::vector<std::string>& metric_keys() {
  static const std::vector<std::string> keys = {"t_start_s",
                                                "t_end_s",
                                                "samples",
                                                "rms_position_error_m",
                                                "max_position_error_m",
                                                "rms_abs_e3_rad",
                                                "max_abs_e3_rad",
                                                "final_position_error_m",
                                                "final_abs_e3_rad",
                                                "settling_time_s",
                                                "max_abs_v_mps",
                                                "max_abs_omega_radps",
                                                "max_abs_wheel_command_mps",
                                                "max_abs_wheel_measured_mps",
                                                "saturated_time_s"};
  return keys;
}

std::optional<double> metric_value(const core::SegmentMetrics& m, std::string_view key) {
  if (key == "t_start_s") return m.t_start_s;
  if (key == "t_end_s") return m.t_end_s;
  if (key == "samples") return static_cast<double>(m.samples);
  if (key == "rms_position_error_m") return m.rms_position_error_m;
  if (key == "max_position_error_m") return m.max_position_error_m;
  if (key == "rms_abs_e3_rad") return m.rms_abs_e3_rad;
  if (key == "max_abs_e3_rad") return m.max_abs_e3_rad;
  if (key == "final_position_error_m") return m.final_position_error_m;
  if (key == "final_abs_e3_rad") return m.final_abs_e3_rad;
  if (key == "settling_time_s") return m.settling_time_s.value_or(std::numeric_limits<double>::infinity());
  if (key == "max_abs_v_mps") return m.max_abs_v_mps;
  if (key == "max_abs_omega_radps") return m.max_abs_omega_radps;
  if (key == "max_abs_wheel_command_mps") return m.max_abs_wheel_command_mps;
  if (key == "max_abs_wheel_measured_mps") return m.max_abs_wheel_measured_mps;
  if (key == "saturated_time_s") return m.saturated_time_s;
  return std::nullopt;
}

Threshold parse_threshold(std::string_view text) {
  const std::string quoted = "'" + std::string(text) + "'";
  const std::size_t op_at = text.find_first_of("<>");
  if (op_at == std::string_view::npos) {
    throw std::invalid_argument("expected METRIC>VALUE, METRIC>=VALUE, METRIC<VALUE or METRIC<=VALUE, got " +
                                quoted);
  }
  Threshold t;
  t.text = std::string(trim(text));
  const bool greater = text[op_at] == '>';
  const bool or_equal = op_at + 1 < text.size() && text[op_at + 1] == '=';
  t.comparison = greater ? (or_equal ? Comparison::kGreaterEqual : Comparison::kGreater)
                         : (or_equal ? Comparison::kLessEqual : Comparison::kLess);
  t.metric = std::string(trim(text.substr(0, op_at)));
  const std::string_view value_text = trim(text.substr(op_at + (or_equal ? 2 : 1)));
  if (t.metric.empty()) throw std::invalid_argument("missing the metric before the operator in " + quoted);
  if (!metric_value(core::SegmentMetrics{}, t.metric)) {
    std::string known;
    for (const auto& k : metric_keys()) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument("unknown metric '" + t.metric + "' in " + quoted + " (known: " + known + ")");
  }
  if (value_text.empty()) throw std::invalid_argument("missing the value after the operator in " + quoted);
  double value = 0;
  std::string_view number = value_text;
  if (!number.empty() && number.front() == '+') number.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(number.data(), number.data() + number.size(), value);
  if (ec != std::errc() || ptr != number.data() + number.size() || !std::isfinite(value)) {
    throw std::invalid_argument("the value '" + std::string(value_text) + "' in " + quoted +
                                " is not a finite number");
  }
  t.value = value;
  return t;
}

std::vector<ThresholdResult> evaluate_thresholds(const std::vector<Threshold>& thresholds,
                                                 const core::SegmentMetrics& run) {
  std::vector<ThresholdResult> out;
  out.reserve(thresholds.size());
  for (const Threshold& t : thresholds) {
    const std::optional<double> v = metric_value(run, t.metric);
    if (!v) throw std::invalid_argument("unknown metric '" + t.metric + "'");
    ThresholdResult r{t, *v, false};
    if (std::isnan(*v)) {
      r.crossed = true;
    } else {
      switch (t.comparison) {
        case Comparison::kGreater:
          r.crossed = *v > t.value;
          break;
        case Comparison::kGreaterEqual:
          r.crossed = *v >= t.value;
          break;
        case Comparison::kLess:
          r.crossed = *v < t.value;
          break;
        case Comparison::kLessEqual:
          r.crossed = *v <= t.value;
          break;
      }
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<ThresholdResult> crossed_thresholds(const std::vector<Threshold>& thresholds,
                                                const core::SegmentMetrics& run) {
  std::vector<ThresholdResult> all = evaluate_thresholds(thresholds, run);
  std::erase_if(all, [](const ThresholdResult& r) { return !r.crossed; });
  return all;
}

// ---------------------------------------------------------------------------------------------

namespace {

constexpr const char* kCss = R"css(
:root { --ink: #1d232a; --muted: #5d6873; --line: #d9dee3; --band: #f4f6f8; --accent: #0072b2; --bad: #b8321e; --good: #1f7a4d; }
* { box-sizing: border-box; }
body { margin: 0; font: 14px/1.45 "DejaVu Sans", "Segoe UI", Helvetica, Arial, sans-serif; color: var(--ink); background: #eef1f4; }
main { max-width: 1180px; margin: 0 auto; padding: 24px 20px 48px; }
header.page { background: #fff; border-top: 4px solid var(--accent); padding: 18px 24px; border-radius: 6px; margin-bottom: 18px; box-shadow: 0 1px 2px rgba(0,0,0,.06); }
header.page h1 { margin: 0 0 2px; font-size: 22px; }
header.page p { margin: 0; color: var(--muted); }
section { background: #fff; border-radius: 6px; padding: 16px 24px 20px; margin-bottom: 18px; box-shadow: 0 1px 2px rgba(0,0,0,.06); }
section h2 { font-size: 16px; margin: 0 0 12px; padding-bottom: 6px; border-bottom: 1px solid var(--line); }
table { border-collapse: collapse; width: 100%; font-variant-numeric: tabular-nums; }
th, td { text-align: left; padding: 5px 10px; border-bottom: 1px solid var(--line); vertical-align: top; }
th { font-weight: 600; color: var(--muted); font-size: 12px; }
tbody tr:nth-child(even) { background: var(--band); }
table.kv th { width: 28%; font-size: 13px; color: var(--muted); }
table.kv td { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 13px; word-break: break-all; }
table.num { font-size: 12.5px; }
table.num td.n, table.num th.n { text-align: right; }
table.num td { white-space: nowrap; }
table.num th, table.num td { padding: 5px 6px; }
table.num td.label { white-space: normal; overflow-wrap: anywhere; min-width: 110px; max-width: 170px; }
table.auto { width: auto; min-width: 50%; }
table.num th { vertical-align: bottom; }
tr.run td { font-weight: 600; background: #e8f1f8; }
.scroll { overflow-x: auto; }
figure { margin: 0 0 14px; }
figure img { width: 100%; height: auto; border: 1px solid var(--line); border-radius: 4px; display: block; }
figcaption { color: var(--muted); font-size: 12px; margin-top: 4px; }
.verdict { display: inline-block; padding: 2px 10px; border-radius: 10px; font-weight: 600; font-size: 12px; color: #fff; }
.verdict.ok { background: var(--good); }
.verdict.bad { background: var(--bad); }
td.kind { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 12px; color: var(--accent); white-space: nowrap; }
.empty { color: var(--muted); font-style: italic; }
footer { color: var(--muted); font-size: 12px; text-align: center; }
)css";

const RenderedImage* find_image(const std::vector<RenderedImage>& images, const std::string& name) {
  for (const RenderedImage& image : images) {
    if (image.file_name == name) return &image;
  }
  return nullptr;
}

std::string seconds_text(const std::optional<double>& s) {
  return s ? human(*s) : std::string("never");
}

void metrics_row(std::string& h, const core::SegmentMetrics& m, bool run_row) {
  h += run_row ? "<tr class=\"run\">" : "<tr>";
  h += "<td class=\"label\">" + html_escape(run_row ? "whole run" : m.label) + "</td>";
  const std::string cells[] = {human(m.t_start_s) + "\u2013" + human(m.t_end_s),
                               std::to_string(m.samples),
                               human(m.rms_position_error_m),
                               human(m.max_position_error_m),
                               human(m.final_position_error_m),
                               human(m.rms_abs_e3_rad),
                               human(m.max_abs_e3_rad),
                               human(m.final_abs_e3_rad),
                               seconds_text(m.settling_time_s),
                               human(m.max_abs_v_mps),
                               human(m.max_abs_omega_radps),
                               human(m.max_abs_wheel_command_mps),
                               human(m.saturated_time_s)};
  for (const std::string& c : cells) h += "<td class=\"n\">" + html_escape(c) + "</td>";
  h += "</tr>\n";
}

}  // namespace

std::string report_html(const ReportData& data, const std::vector<RenderedImage>& images) {
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  h += "<title>TrackStation report \u2014 " + html_escape(data.title) + "</title>\n";
  h += "<style>" + std::string(kCss) + "</style>\n</head>\n<body>\n<main>\n";

  // Heading with the verdict of the thresholds.
  const core::SegmentMetrics& run = data.metrics.run;
  h += "<header class=\"page\"><h1>Run report \u2014 " + html_escape(data.title) + "</h1>\n<p>";
  h += human(run.t_end_s - run.t_start_s) + " s, " + std::to_string(run.samples) + " samples, " +
       std::to_string(data.metrics.segments.size()) + " segment(s); position error RMS " +
       human(run.rms_position_error_m) + " m, max " + human(run.max_position_error_m) + " m, final " +
       human(run.final_position_error_m) + " m";
  if (!data.thresholds.empty()) {
    const auto crossed = std::count_if(data.thresholds.begin(), data.thresholds.end(),
                                       [](const ThresholdResult& r) { return r.crossed; });
    h += crossed == 0 ? " &nbsp;<span class=\"verdict ok\">thresholds passed</span>"
                      : " &nbsp;<span class=\"verdict bad\">" + std::to_string(crossed) +
                            " threshold(s) crossed</span>";
  }
  h += "</p></header>\n";

  // Header table.
  h += "<section id=\"header\"><h2>Run</h2>\n";
  if (data.header.empty()) {
    h += "<p class=\"empty\">No header.</p>\n";
  } else {
    h += "<table class=\"kv\"><tbody>\n";
    for (const auto& [key, value] : data.header)
      h += "<tr><th>" + html_escape(key) + "</th><td>" + html_escape(value) + "</td></tr>\n";
    h += "</tbody></table>\n";
  }
  h += "</section>\n";

  // Thresholds.
  if (!data.thresholds.empty()) {
    h += "<section id=\"thresholds\"><h2>Thresholds (--fail-if)</h2>\n<table class=\"num auto\"><thead><tr>"
         "<th>threshold</th><th class=\"n\">value</th><th>result</th></tr></thead><tbody>\n";
    for (const ThresholdResult& r : data.thresholds) {
      h += "<tr><td>" +
           html_escape(r.threshold.metric + " " + comparison_text(r.threshold.comparison) + " " +
                       human(r.threshold.value)) +
           "</td><td class=\"n\">" + html_escape(human(r.actual)) + "</td><td>" +
           (r.crossed ? "<span class=\"verdict bad\">crossed</span>"
                      : "<span class=\"verdict ok\">ok</span>") +
           "</td></tr>\n";
    }
    h += "</tbody></table>\n</section>\n";
  }

  // Plots.
  h += "<section id=\"plots\"><h2>Plots</h2>\n";
  struct Figure {
    const char* file;
    const char* caption;
  };
  const Figure figures[] = {
      {"xy.png", "XY path: reference (dashed) and robot, equal scales, segment starts marked."},
      {"velocities.png",
       "v and \u03c9 against time: reference, commanded, measured; dashed lines: segment starts."},
      {"errors.png", "Tracking error e\u2081, e\u2082 (robot frame) and e\u2083 against time."},
      {"link.png", "Link statistics against time: bytes/s, frames/s, CRC errors, loss %, per node."},
  };
  for (const Figure& f : figures) {
    const RenderedImage* image = find_image(images, f.file);
    if (image == nullptr) continue;
    h += "<figure><img alt=\"" + html_escape(f.file) + "\" src=\"data:image/png;base64,";
    h += image->bytes.toBase64().toStdString();
    h += "\"><figcaption>" + html_escape(f.caption) + " (also as " +
         html_escape(std::string(f.file).substr(0, std::string(f.file).size() - 4)) +
         ".svg)</figcaption></figure>\n";
  }
  h += "</section>\n";

  // Metrics.
  h += "<section id=\"metrics\"><h2>Metrics per segment</h2>\n<div class=\"scroll\"><table "
       "class=\"num\"><thead><tr>"
       "<th>segment</th><th class=\"n\">t [s]</th><th class=\"n\">samples</th>"
       "<th class=\"n\">RMS pos. err. [m]</th><th class=\"n\">max pos. err. [m]</th>"
       "<th class=\"n\">final pos. err. [m]</th><th class=\"n\">RMS |e\u2083| [rad]</th>"
       "<th class=\"n\">max |e\u2083| [rad]</th><th class=\"n\">final |e\u2083| [rad]</th>"
       "<th class=\"n\">settling [s]</th><th class=\"n\">max |v| [m/s]</th>"
       "<th class=\"n\">max |\u03c9| [rad/s]</th><th class=\"n\">max |wheel cmd| [m/s]</th>"
       "<th class=\"n\">saturated [s]</th></tr></thead><tbody>\n";
  metrics_row(h, data.metrics.run, true);
  for (const auto& m : data.metrics.segments) metrics_row(h, m, false);
  h +=
      "</tbody></table></div>\n<p class=\"empty\">Position errors use the pose the controller saw; settling: "
      "until the errors stay inside the band to the segment's end. All values also in metrics.json.</p>\n"
      "</section>\n";

  // Events.
  h += "<section id=\"events\"><h2>Events</h2>\n";
  if (data.events.empty()) {
    h += "<p class=\"empty\">No events recorded.</p>\n";
  } else {
    h += "<table><thead><tr><th class=\"n\">t [s]</th><th>kind</th><th>event</th></tr></thead><tbody>\n";
    for (const ReportEvent& e : data.events) {
      h += "<tr><td class=\"n\">" + html_escape(human(e.t_s)) + "</td><td class=\"kind\">" +
           html_escape(e.kind) + "</td><td>" + html_escape(e.text) + "</td></tr>\n";
    }
    h += "</tbody></table>\n";
  }
  h += "</section>\n";
  h += "<footer>TrackStation report. Files next to this page: xy, velocities, errors";
  h += data.link.has_data() ? ", link" : "";
  h += " (.png, .svg), metrics.json.</footer>\n</main>\n</body>\n</html>\n";
  return h;
}

std::vector<RenderedImage> render_report(const ReportData& data, int width_px, int height_px) {
  std::vector<RenderedImage> files = render_run_plots(data.run, width_px, height_px, kPngAndSvg);
  LinkPlotData link = data.link;
  if (link.trajectory_name.empty()) link.trajectory_name = data.run.trajectory_name;
  for (auto& image : render_link_plots(link, width_px, std::max(height_px, width_px * 4 / 5), kPngAndSvg))
    files.push_back(std::move(image));
  files.push_back({"metrics.json", QByteArray::fromStdString(metrics_json(data.metrics, data.header))});
  const std::string html = report_html(data, files);
  files.push_back({"report.html", QByteArray::fromStdString(html)});
  return files;
}

std::vector<std::string> write_report(const ReportData& data, const std::string& dir, int width_px,
                                      int height_px) {
  return write_images(render_report(data, width_px, height_px), dir);
}

}  // namespace ts::ui
