// The trajectory file, version 1 (docs/file-formats.md): read into a TrajectoryDocument, then sampled.
#include "trackstation/formats/trajectory_file.hpp"

#include <QDir>
#include <QFileInfo>

#include <cmath>
#include <new>
#include <stdexcept>
#include <string_view>
#include <variant>

#include "trackstation/core/angles.hpp"
#include "trackstation/formats/json_reader.hpp"

namespace ts::formats {

namespace {

using detail::JsonArray;
using detail::JsonObject;
using detail::number_text;

/// Refuse files that would sample into an absurd number of samples (a typo like 1e9 s).
constexpr double kMaxSamples = 10'000'000.0;

std::optional<AngleValue> read_angle(const JsonObject& o, std::string_view base, bool required) {
  const std::string rad = std::string(base) + "_rad";
  const std::string deg = std::string(base) + "_deg";
  const std::string_view which = o.one_of(rad, deg, required);
  if (which.empty()) return std::nullopt;
  return AngleValue{o.number(which), which == deg};
}

PoseValue read_pose(const JsonObject& o) {
  o.allow_only({"x_m", "y_m", "theta_rad", "theta_deg"});
  const double x = o.number("x_m");
  const double y = o.number("y_m");
  return {x, y, *read_angle(o, "theta", true)};
}

core::DrivingDirection read_direction(const JsonObject& o) {
  if (!o.has("direction")) return core::DrivingDirection::kForward;
  return o.choice("direction", {"forward", "reverse"}, "direction") == "reverse"
             ? core::DrivingDirection::kReverse
             : core::DrivingDirection::kForward;
}

SegmentSpec read_segment(const JsonObject& s) {
  const std::string type = s.choice("type", {"straight", "arc", "turn", "heading_change"}, "segment type");
  if (type == "straight") {
    s.allow_only({"type", "v_mps", "duration_s", "distance_m"});
    const double v = s.number("v_mps");
    if (s.one_of("duration_s", "distance_m", true) == "duration_s") {
      const double duration = s.positive("duration_s", s.number("duration_s"));
      return StraightSpec{v, duration, 0.0, false};
    }
    const double distance = s.positive("distance_m", s.number("distance_m"));
    if (v == 0.0) s.fail("v_mps", "must not be zero when the straight is given by distance_m");
    const double duration = distance / std::abs(v);
    if (!std::isfinite(duration)) s.fail("distance_m", "distance_m / |v_mps| is not a finite duration");
    return StraightSpec{v, 0.0, distance, true};
  }
  if (type == "arc") {
    s.allow_only({"type", "v_mps", "omega_radps", "duration_s"});
    const double v = s.number("v_mps");
    const double omega = s.number("omega_radps");
    const double duration = s.positive("duration_s", s.number("duration_s"));
    return ArcSpec{v, omega, duration};
  }
  if (type == "turn") {
    s.allow_only({"type", "angle_rad", "angle_deg", "rate_radps"});
    const AngleValue angle = *read_angle(s, "angle", true);
    if (angle.value == 0.0) s.fail(angle.degrees ? "angle_deg" : "angle_rad", "must not be zero");
    const double rate = s.positive("rate_radps", s.number("rate_radps"));
    return TurnSpec{angle, rate};
  }
  // heading_change
  s.allow_only({"type", "delta_rad", "delta_deg"});
  return HeadingChangeSpec{*read_angle(s, "delta", true)};
}

PathSpec read_path(const JsonObject& path) {
  const std::string type = path.choice(
      "type", {"segments", "arc_sequence", "circle", "lissajous", "expression", "table"}, "path type");

  if (type == "segments") {
    path.allow_only({"type", "segments"});
    const JsonArray list = path.array("segments");
    if (list.empty()) list.fail_here("must contain at least one segment");
    SegmentsPathSpec out;
    for (qsizetype i = 0; i < list.size(); ++i) out.segments.push_back(read_segment(list.object_at(i)));
    return out;
  }

  if (type == "arc_sequence") {
    path.allow_only({"type", "v_mps", "rows"});
    ArcSequencePathSpec out{path.number("v_mps"), {}};
    const JsonArray rows = path.array("rows");
    if (rows.empty()) rows.fail_here("must contain at least one row");
    double previous = 0.0;
    for (qsizetype i = 0; i < rows.size(); ++i) {
      const JsonObject row = rows.object_at(i);
      row.allow_only({"until_s", "omega_radps"});
      const double until = row.number("until_s");
      if (i == 0) {
        row.positive("until_s", until);
      } else if (!(until > previous)) {
        row.fail("until_s", "must be greater than the previous row's until_s (" + number_text(previous) +
                                "), got " + number_text(until));
      }
      out.rows.push_back({until, row.number("omega_radps")});
      previous = until;
    }
    return out;
  }

  if (type == "circle") {
    path.allow_only({"type", "center_x_m", "center_y_m", "radius_m", "rate_radps", "phase_rad", "phase_deg",
                     "duration_s", "direction"});
    CirclePathSpec out;
    out.center_x_m = path.number("center_x_m");
    out.center_y_m = path.number("center_y_m");
    out.radius_m = path.positive("radius_m", path.number("radius_m"));
    out.rate_radps = path.nonzero("rate_radps", path.number("rate_radps"));
    out.phase = read_angle(path, "phase", false);
    out.duration_s = path.positive("duration_s", path.number("duration_s"));
    out.direction = read_direction(path);
    return out;
  }

  if (type == "lissajous") {
    path.allow_only({"type", "center_x_m", "center_y_m", "ax_m", "ay_m", "fx_radps", "fy_radps", "duration_s",
                     "direction"});
    LissajousPathSpec out;
    out.center_x_m = path.number("center_x_m");
    out.center_y_m = path.number("center_y_m");
    out.ax_m = path.positive("ax_m", path.number("ax_m"));
    out.ay_m = path.positive("ay_m", path.number("ay_m"));
    out.fx_radps = path.nonzero("fx_radps", path.number("fx_radps"));
    out.fy_radps = path.nonzero("fy_radps", path.number("fy_radps"));
    out.duration_s = path.positive("duration_s", path.number("duration_s"));
    out.direction = read_direction(path);
    return out;
  }

  if (type == "expression") {
    path.allow_only({"type", "x", "y", "t_start_s", "t_end_s", "direction"});
    ExpressionPathSpec out;
    out.x = path.string("x");
    out.y = path.string("y");
    if (out.x.find_first_not_of(" \t\r\n") == std::string::npos) path.fail("x", "expression is empty");
    if (out.y.find_first_not_of(" \t\r\n") == std::string::npos) path.fail("y", "expression is empty");
    out.t_start_s = path.number_or("t_start_s", 0.0);
    out.t_end_s = path.number("t_end_s");
    if (!(out.t_end_s > out.t_start_s)) {
      path.fail("t_end_s", "must be greater than t_start_s (" + number_text(out.t_start_s) + "), got " +
                               number_text(out.t_end_s));
    }
    out.direction = read_direction(path);
    // Check each expression on its own so the error names the field that is wrong.
    const auto check = [&](std::string_view key, const std::string& xe, const std::string& ye) {
      try {
        const core::ExpressionCurve probe(xe, ye, out.t_start_s, out.t_end_s);
      } catch (const std::invalid_argument& e) {
        path.fail(key, e.what());
      }
    };
    check("x", out.x, "0");
    check("y", "0", out.y);
    return out;
  }

  // table
  path.allow_only({"type", "file", "direction"});
  TablePathSpec out;
  out.file = path.string("file");
  if (out.file.empty()) path.fail("file", "must not be empty");
  out.direction = read_direction(path);
  return out;
}

std::string stem_of(const std::string& path) {
  return path.empty() ? std::string()
                      : QFileInfo(QString::fromStdString(path)).completeBaseName().toStdString();
}

/// Errors of sampling a document, at the JSON paths the reader would name.
[[noreturn]] void fail_at_path(const std::string& file, const std::string& reason) {
  throw FormatError(file, "$.path", reason);
}

void check_sample_count(const std::string& file, double duration_s, double sample_time_s) {
  const double samples = duration_s / sample_time_s;
  if (!(samples <= kMaxSamples)) {
    fail_at_path(file, "the path lasts " + number_text(duration_s) + " s, which at a sample time of " +
                           number_text(sample_time_s) + " s is more than " + number_text(kMaxSamples) +
                           " samples");
  }
}

/// Runs a core call, turning its std::invalid_argument (and friends) into a FormatError at $.path.
template <typename F>
auto at_path(const std::string& file, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const FormatError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    fail_at_path(file, e.what());
  }
}

std::string resolve_relative(const std::string& json_path, const std::string& file) {
  const QString f = QString::fromStdString(file);
  if (QDir::isAbsolutePath(f)) return file;
  const QString base =
      json_path.empty() ? QDir::currentPath() : QFileInfo(QString::fromStdString(json_path)).absolutePath();
  return QDir::cleanPath(QDir(base).filePath(f)).toStdString();
}

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

/// start: the reference start pose (segment forms) or the curve frame's placement (curves).
core::Trajectory sample_path(const PathSpec& spec, const core::Pose& start, double sample_time_s,
                             const std::string& file) {
  const core::Placement placement{start};
  return std::visit(
      Overloaded{
          [&](const SegmentsPathSpec& p) {
            if (p.segments.empty()) fail_at_path(file, "must contain at least one segment");
            core::SegmentPath segments{start, {}};
            double total = 0.0;
            for (const SegmentSpec& s : p.segments) {
              total += segment_duration_s(s);
              segments.segments.push_back(to_core_segment(s));
            }
            check_sample_count(file, total, sample_time_s);
            return at_path(file, [&] { return core::sample_segments(segments, sample_time_s); });
          },
          [&](const ArcSequencePathSpec& p) {
            if (p.rows.empty()) fail_at_path(file, "must contain at least one row");
            const core::ArcSequence sequence{start, p.v_mps, p.rows};
            check_sample_count(file, p.rows.back().until_s, sample_time_s);
            return at_path(
                file, [&] { return core::sample_segments(core::to_segment_path(sequence), sample_time_s); });
          },
          [&](const CirclePathSpec& p) {
            check_sample_count(file, p.duration_s, sample_time_s);
            return at_path(file, [&] {
              const core::CircleCurve curve(p.center_x_m, p.center_y_m, p.radius_m, p.rate_radps,
                                            p.phase ? p.phase->rad() : 0.0, p.duration_s);
              return core::sample_curve(curve, sample_time_s, p.direction, placement);
            });
          },
          [&](const LissajousPathSpec& p) {
            check_sample_count(file, p.duration_s, sample_time_s);
            return at_path(file, [&] {
              const core::LissajousCurve curve(p.center_x_m, p.center_y_m, p.ax_m, p.ay_m, p.fx_radps,
                                               p.fy_radps, p.duration_s);
              return core::sample_curve(curve, sample_time_s, p.direction, placement);
            });
          },
          [&](const ExpressionPathSpec& p) {
            check_sample_count(file, p.t_end_s - p.t_start_s, sample_time_s);
            return at_path(file, [&] {
              const core::ExpressionCurve curve(p.x, p.y, p.t_start_s, p.t_end_s);
              return core::sample_curve(curve, sample_time_s, p.direction, placement);
            });
          },
          [&](const TablePathSpec& p) {
            if (p.file.empty()) throw FormatError(file, "$.path.file", "must not be empty");
            const std::string csv = resolve_relative(file, p.file);
            std::optional<core::TableCurve> curve;
            try {
              curve.emplace(load_table_csv(csv));
            } catch (const FormatError& e) {
              throw FormatError(file, "$.path.file", e.what());
            }
            check_sample_count(file, curve->t_end_s() - curve->t_start_s(), sample_time_s);
            return at_path(file,
                           [&] { return core::sample_curve(*curve, sample_time_s, p.direction, placement); });
          },
      },
      spec);
}

}  // namespace

double AngleValue::rad() const {
  return degrees ? core::deg_to_rad(value) : value;
}

double StraightSpec::duration() const {
  return by_distance ? distance_m / std::abs(v_mps) : duration_s;
}

bool ArcSequencePathSpec::operator==(const ArcSequencePathSpec& o) const {
  if (v_mps != o.v_mps || rows.size() != o.rows.size()) return false;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].until_s != o.rows[i].until_s || rows[i].omega_radps != o.rows[i].omega_radps) return false;
  }
  return true;
}

core::Segment to_core_segment(const SegmentSpec& spec) {
  return std::visit(
      Overloaded{
          [](const StraightSpec& s) -> core::Segment {
            return core::Straight{s.v_mps, s.duration()};
          },
          [](const ArcSpec& s) -> core::Segment {
            return core::Arc{s.v_mps, s.omega_radps, s.duration_s};
          },
          [](const TurnSpec& s) -> core::Segment {
            return core::TurnInPlace{s.angle.rad(), s.rate_radps};
          },
          [](const HeadingChangeSpec& s) -> core::Segment { return core::HeadingChange{s.delta.rad()}; },
      },
      spec);
}

double segment_duration_s(const SegmentSpec& spec) {
  return std::visit(Overloaded{
                        [](const StraightSpec& s) { return s.duration(); },
                        [](const ArcSpec& s) { return s.duration_s; },
                        [](const TurnSpec& s) { return std::abs(s.angle.rad()) / s.rate_radps; },
                        [](const HeadingChangeSpec&) { return 0.0; },
                    },
                    spec);
}

const char* path_type_name(const PathSpec& path) {
  static constexpr const char* kNames[] = {"segments",  "arc_sequence", "circle",
                                           "lissajous", "expression",   "table"};
  return kNames[path.index()];
}

TrajectoryDocument parse_trajectory_document(const std::string& json_text, const std::string& path) {
  const QByteArray bytes = QByteArray::fromStdString(json_text);
  const JsonObject root(detail::parse_json_object(bytes, path), "$", &path);
  detail::check_format_and_version(root, kTrajectoryFormat, kTrajectoryVersion, "trackstation trajectory");
  root.allow_only({"format", "version", "name", "description", "sample_time_s", "reference_start",
                   "robot_initial", "path"});

  TrajectoryDocument out;
  out.name = root.optional_string("name").value_or("");
  out.description = root.optional_string("description").value_or("");
  out.sample_time_s = root.positive("sample_time_s", root.number_or("sample_time_s", 0.1));
  if (const auto r = root.optional_object("reference_start")) out.reference_start = read_pose(*r);
  if (const auto r = root.optional_object("robot_initial")) out.robot_initial = read_pose(*r);
  out.path = read_path(root.object("path"));
  return out;
}

TrajectoryDocument load_trajectory_document(const std::string& path) {
  const QByteArray bytes = detail::read_file_bytes(path);
  return parse_trajectory_document(bytes.toStdString(), path);
}

TrajectoryFile sample_trajectory_document(const TrajectoryDocument& document, const std::string& path,
                                          std::optional<double> sample_time_override_s) {
  TrajectoryFile out;
  out.path = path;
  out.name = document.name.empty() ? stem_of(path) : document.name;
  out.description = document.description;
  out.sample_time_s = document.sample_time_s;
  if (!(out.sample_time_s > 0.0) || !std::isfinite(out.sample_time_s)) {
    throw FormatError(path, "$.sample_time_s", "must be > 0 (got " + number_text(out.sample_time_s) + ")");
  }
  if (sample_time_override_s) {
    const double ts = *sample_time_override_s;
    if (!(ts > 0.0) || !std::isfinite(ts)) {
      throw FormatError(path, "sample time override", "must be > 0 and finite (got " + number_text(ts) + ")");
    }
    out.sample_time_s = ts;
  }
  const core::Pose start = document.reference_start ? document.reference_start->pose() : core::Pose{};
  out.trajectory = sample_path(document.path, start, out.sample_time_s, path);
  out.trajectory.name = out.name;
  out.trajectory.sample_time_s = out.sample_time_s;
  if (document.robot_initial) out.trajectory.robot_initial = document.robot_initial->pose();
  return out;
}

TrajectoryFile parse_trajectory_json(const std::string& json_text, const std::string& path,
                                     std::optional<double> sample_time_override_s) {
  return sample_trajectory_document(parse_trajectory_document(json_text, path), path, sample_time_override_s);
}

TrajectoryFile load_trajectory_file(const std::string& path, std::optional<double> sample_time_override_s) {
  const QByteArray bytes = detail::read_file_bytes(path);
  return parse_trajectory_json(bytes.toStdString(), path, sample_time_override_s);
}

core::Trajectory trajectory_from_table_csv(const std::string& path, double sample_time_s) {
  if (!(sample_time_s > 0.0) || !std::isfinite(sample_time_s)) {
    throw FormatError(path, "",
                      "sample time must be > 0 and finite (got " + number_text(sample_time_s) + ")");
  }
  const core::TableCurve curve = load_table_csv(path);
  if (!((curve.t_end_s() - curve.t_start_s()) / sample_time_s <= kMaxSamples)) {
    throw FormatError(path, "",
                      "the table at a sample time of " + number_text(sample_time_s) +
                          " s would be more than " + number_text(kMaxSamples) + " samples");
  }
  core::Trajectory trajectory;
  try {
    trajectory = core::sample_curve(curve, sample_time_s, core::DrivingDirection::kForward);
  } catch (const std::invalid_argument& e) {
    throw FormatError(path, "", e.what());
  }
  trajectory.name = stem_of(path);
  trajectory.sample_time_s = sample_time_s;
  return trajectory;
}

}  // namespace ts::formats
