// The trajectory file, version 1 (docs/file-formats.md).
#include "trackstation/formats/trajectory_file.hpp"

#include <QDir>
#include <QFileInfo>

#include <cmath>
#include <new>
#include <stdexcept>

#include "json_reader.hpp"

namespace ts::formats {

namespace {

using detail::JsonArray;
using detail::JsonObject;
using detail::number_text;

/// Refuse files that would sample into an absurd number of samples (a typo like 1e9 s).
constexpr double kMaxSamples = 10'000'000.0;

core::Pose read_pose(const JsonObject& o) {
  o.allow_only({"x_m", "y_m", "theta_rad", "theta_deg"});
  return {o.number("x_m"), o.number("y_m"), *o.angle("theta", true)};
}

core::DrivingDirection read_direction(const JsonObject& o) {
  if (!o.has("direction")) return core::DrivingDirection::kForward;
  return o.choice("direction", {"forward", "reverse"}, "direction") == "reverse"
             ? core::DrivingDirection::kReverse
             : core::DrivingDirection::kForward;
}

/// A segment and how long it lasts (for the sample-count guard).
struct ReadSegment {
  core::Segment segment;
  double duration_s;
};

ReadSegment read_segment(const JsonObject& s) {
  const std::string type = s.choice("type", {"straight", "arc", "turn", "heading_change"}, "segment type");
  if (type == "straight") {
    s.allow_only({"type", "v_mps", "duration_s", "distance_m"});
    const double v = s.number("v_mps");
    if (s.one_of("duration_s", "distance_m", true) == "duration_s") {
      const double duration = s.positive("duration_s", s.number("duration_s"));
      return {core::Straight{v, duration}, duration};
    }
    const double distance = s.positive("distance_m", s.number("distance_m"));
    if (v == 0.0) s.fail("v_mps", "must not be zero when the straight is given by distance_m");
    const double duration = distance / std::abs(v);
    if (!std::isfinite(duration)) s.fail("distance_m", "distance_m / |v_mps| is not a finite duration");
    return {core::Straight{v, duration}, duration};
  }
  if (type == "arc") {
    s.allow_only({"type", "v_mps", "omega_radps", "duration_s"});
    const double v = s.number("v_mps");
    const double omega = s.number("omega_radps");
    const double duration = s.positive("duration_s", s.number("duration_s"));
    return {core::Arc{v, omega, duration}, duration};
  }
  if (type == "turn") {
    s.allow_only({"type", "angle_rad", "angle_deg", "rate_radps"});
    const double angle = *s.angle("angle", true);
    if (angle == 0.0) s.fail(s.has("angle_rad") ? "angle_rad" : "angle_deg", "must not be zero");
    const double rate = s.positive("rate_radps", s.number("rate_radps"));
    return {core::TurnInPlace{angle, rate}, std::abs(angle) / rate};
  }
  // heading_change
  s.allow_only({"type", "delta_rad", "delta_deg"});
  return {core::HeadingChange{*s.angle("delta", true)}, 0.0};
}

void check_sample_count(const JsonObject& path, double duration_s, double sample_time_s) {
  const double samples = duration_s / sample_time_s;
  if (!(samples <= kMaxSamples)) {
    path.fail_here("the path lasts " + number_text(duration_s) + " s, which at a sample time of " +
                   number_text(sample_time_s) + " s is more than " + number_text(kMaxSamples) + " samples");
  }
}

/// Runs a core call, turning its std::invalid_argument (and friends) into a FormatError at $.path.
template <typename F>
auto at_path(const JsonObject& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const FormatError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    path.fail_here(e.what());
  }
}

std::string resolve_relative(const std::string& json_path, const std::string& file) {
  const QString f = QString::fromStdString(file);
  if (QDir::isAbsolutePath(f)) return file;
  const QString base =
      json_path.empty() ? QDir::currentPath() : QFileInfo(QString::fromStdString(json_path)).absolutePath();
  return QDir::cleanPath(QDir(base).filePath(f)).toStdString();
}

/// start: the reference start pose (segment forms) or the curve frame's placement (curves).
core::Trajectory read_path(const JsonObject& path, const core::Pose& start, double sample_time_s,
                           const std::string& json_file) {
  const std::string type = path.choice(
      "type", {"segments", "arc_sequence", "circle", "lissajous", "expression", "table"}, "path type");
  const core::Placement placement{start};

  if (type == "segments") {
    path.allow_only({"type", "segments"});
    const JsonArray list = path.array("segments");
    if (list.empty()) list.fail_here("must contain at least one segment");
    core::SegmentPath segments{start, {}};
    double total = 0.0;
    for (qsizetype i = 0; i < list.size(); ++i) {
      ReadSegment s = read_segment(list.object_at(i));
      total += s.duration_s;
      segments.segments.push_back(s.segment);
    }
    check_sample_count(path, total, sample_time_s);
    return at_path(path, [&] { return core::sample_segments(segments, sample_time_s); });
  }

  if (type == "arc_sequence") {
    path.allow_only({"type", "v_mps", "rows"});
    core::ArcSequence sequence{start, path.number("v_mps"), {}};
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
      sequence.rows.push_back({until, row.number("omega_radps")});
      previous = until;
    }
    check_sample_count(path, previous, sample_time_s);
    return at_path(path,
                   [&] { return core::sample_segments(core::to_segment_path(sequence), sample_time_s); });
  }

  if (type == "circle") {
    path.allow_only({"type", "center_x_m", "center_y_m", "radius_m", "rate_radps", "phase_rad", "phase_deg",
                     "duration_s", "direction"});
    const double cx = path.number("center_x_m");
    const double cy = path.number("center_y_m");
    const double radius = path.positive("radius_m", path.number("radius_m"));
    const double rate = path.nonzero("rate_radps", path.number("rate_radps"));
    const double phase = path.angle("phase", false).value_or(0.0);
    const double duration = path.positive("duration_s", path.number("duration_s"));
    const core::DrivingDirection direction = read_direction(path);
    check_sample_count(path, duration, sample_time_s);
    return at_path(path, [&] {
      const core::CircleCurve curve(cx, cy, radius, rate, phase, duration);
      return core::sample_curve(curve, sample_time_s, direction, placement);
    });
  }

  if (type == "lissajous") {
    path.allow_only({"type", "center_x_m", "center_y_m", "ax_m", "ay_m", "fx_radps", "fy_radps", "duration_s",
                     "direction"});
    const double cx = path.number("center_x_m");
    const double cy = path.number("center_y_m");
    const double ax = path.positive("ax_m", path.number("ax_m"));
    const double ay = path.positive("ay_m", path.number("ay_m"));
    const double fx = path.nonzero("fx_radps", path.number("fx_radps"));
    const double fy = path.nonzero("fy_radps", path.number("fy_radps"));
    const double duration = path.positive("duration_s", path.number("duration_s"));
    const core::DrivingDirection direction = read_direction(path);
    check_sample_count(path, duration, sample_time_s);
    return at_path(path, [&] {
      const core::LissajousCurve curve(cx, cy, ax, ay, fx, fy, duration);
      return core::sample_curve(curve, sample_time_s, direction, placement);
    });
  }

  if (type == "expression") {
    path.allow_only({"type", "x", "y", "t_start_s", "t_end_s", "direction"});
    const std::string x = path.string("x");
    const std::string y = path.string("y");
    if (x.find_first_not_of(" \t\r\n") == std::string::npos) path.fail("x", "expression is empty");
    if (y.find_first_not_of(" \t\r\n") == std::string::npos) path.fail("y", "expression is empty");
    const double t0 = path.number_or("t_start_s", 0.0);
    const double t1 = path.number("t_end_s");
    if (!(t1 > t0)) {
      path.fail("t_end_s",
                "must be greater than t_start_s (" + number_text(t0) + "), got " + number_text(t1));
    }
    const core::DrivingDirection direction = read_direction(path);
    check_sample_count(path, t1 - t0, sample_time_s);
    // Check each expression on its own so the error names the field that is wrong.
    const auto check = [&](std::string_view key, const std::string& xe, const std::string& ye) {
      try {
        const core::ExpressionCurve probe(xe, ye, t0, t1);
      } catch (const std::invalid_argument& e) {
        path.fail(key, e.what());
      }
    };
    check("x", x, "0");
    check("y", "0", y);
    return at_path(path, [&] {
      const core::ExpressionCurve curve(x, y, t0, t1);
      return core::sample_curve(curve, sample_time_s, direction, placement);
    });
  }

  // table
  path.allow_only({"type", "file", "direction"});
  const std::string file = path.string("file");
  if (file.empty()) path.fail("file", "must not be empty");
  const core::DrivingDirection direction = read_direction(path);
  const std::string csv = resolve_relative(json_file, file);
  std::optional<core::TableCurve> curve;
  try {
    curve.emplace(load_table_csv(csv));
  } catch (const FormatError& e) {
    path.fail("file", e.what());
  }
  check_sample_count(path, curve->t_end_s() - curve->t_start_s(), sample_time_s);
  return at_path(path, [&] { return core::sample_curve(*curve, sample_time_s, direction, placement); });
}

std::string stem_of(const std::string& path) {
  return path.empty() ? std::string()
                      : QFileInfo(QString::fromStdString(path)).completeBaseName().toStdString();
}

}  // namespace

TrajectoryFile parse_trajectory_json(const std::string& json_text, const std::string& path,
                                     std::optional<double> sample_time_override_s) {
  const QByteArray bytes = QByteArray::fromStdString(json_text);
  const JsonObject root(detail::parse_json_object(bytes, path), "$", &path);
  detail::check_format_and_version(root, kTrajectoryFormat, kTrajectoryVersion, "trackstation trajectory");
  root.allow_only({"format", "version", "name", "description", "sample_time_s", "reference_start",
                   "robot_initial", "path"});

  TrajectoryFile out;
  out.path = path;
  out.name = root.optional_string("name").value_or(stem_of(path));
  out.description = root.optional_string("description").value_or("");
  out.sample_time_s = root.positive("sample_time_s", root.number_or("sample_time_s", 0.1));
  if (sample_time_override_s) {
    const double ts = *sample_time_override_s;
    if (!(ts > 0.0) || !std::isfinite(ts)) {
      throw FormatError(path, "sample time override", "must be > 0 and finite (got " + number_text(ts) + ")");
    }
    out.sample_time_s = ts;
  }

  const std::optional<JsonObject> start_object = root.optional_object("reference_start");
  const core::Pose start = start_object ? read_pose(*start_object) : core::Pose{};
  std::optional<core::Pose> robot_initial;
  if (const auto r = root.optional_object("robot_initial")) robot_initial = read_pose(*r);

  out.trajectory = read_path(root.object("path"), start, out.sample_time_s, path);
  out.trajectory.name = out.name;
  out.trajectory.sample_time_s = out.sample_time_s;
  out.trajectory.robot_initial = robot_initial;
  return out;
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
