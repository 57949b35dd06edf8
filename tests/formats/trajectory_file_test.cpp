// The trajectory file: valid documents of every path type, and every error the reader reports.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "test_support.hpp"
#include "trackstation/formats/trajectory_file.hpp"

namespace ts::formats {
namespace {

using test::contains;
using test::expect_format_error;

constexpr double kPi = std::numbers::pi;
const std::string kFile = "test.json";

/// A version-1 document with the given "path" object and extra top-level members.
std::string doc(const std::string& path, const std::string& extra = "") {
  return R"({"format": "trackstation.trajectory", "version": 1, )" + extra + (extra.empty() ? "" : ", ") +
         R"("path": )" + path + "}";
}

const std::string kStraight =
    R"({"type": "segments", "segments": [{"type": "straight", "v_mps": 0.1, "duration_s": 2}]})";

std::string segments(const std::string& list) {
  return R"({"type": "segments", "segments": [)" + list + "]}";
}

FormatError error_of(const std::string& json) {
  return expect_format_error([&] { parse_trajectory_json(json, kFile); });
}

// ---- valid documents ---------------------------------------------------------------------------

TEST(TrajectoryFile, MinimalSegmentsWithDefaults) {
  const TrajectoryFile f = parse_trajectory_json(doc(kStraight), kFile);
  EXPECT_EQ(f.path, kFile);
  EXPECT_EQ(f.name, "test");  // the file's base name when "name" is absent
  EXPECT_EQ(f.description, "");
  EXPECT_DOUBLE_EQ(f.sample_time_s, 0.1);
  EXPECT_DOUBLE_EQ(f.trajectory.sample_time_s, 0.1);
  EXPECT_FALSE(f.trajectory.robot_initial.has_value());
  ASSERT_EQ(f.trajectory.samples.size(), 21u);
  EXPECT_NEAR(f.trajectory.samples.back().x_m, 0.2, 1e-12);
  EXPECT_NEAR(f.trajectory.samples.back().t_s, 2.0, 1e-12);
}

TEST(TrajectoryFile, TopLevelFields) {
  const TrajectoryFile f =
      parse_trajectory_json(doc(kStraight, R"("name": "N", "description": "D", "sample_time_s": 0.5,
                        "reference_start": {"x_m": 1, "y_m": 2, "theta_deg": 90},
                        "robot_initial": {"x_m": -1, "y_m": -2, "theta_rad": 0.25})"),
                            kFile);
  EXPECT_EQ(f.name, "N");
  EXPECT_EQ(f.trajectory.name, "N");
  EXPECT_EQ(f.description, "D");
  EXPECT_DOUBLE_EQ(f.sample_time_s, 0.5);
  ASSERT_EQ(f.trajectory.samples.size(), 5u);
  EXPECT_NEAR(f.trajectory.samples.front().x_m, 1.0, 1e-12);
  EXPECT_NEAR(f.trajectory.samples.front().theta_rad, kPi / 2, 1e-12);
  EXPECT_NEAR(f.trajectory.samples.back().y_m, 2.2, 1e-12);
  ASSERT_TRUE(f.trajectory.robot_initial.has_value());
  EXPECT_DOUBLE_EQ(f.trajectory.robot_initial->x_m, -1.0);
  EXPECT_DOUBLE_EQ(f.trajectory.robot_initial->y_m, -2.0);
  EXPECT_DOUBLE_EQ(f.trajectory.robot_initial->theta_rad, 0.25);
}

TEST(TrajectoryFile, SampleTimeOverride) {
  const TrajectoryFile f = parse_trajectory_json(doc(kStraight, R"("sample_time_s": 0.5)"), kFile, 0.05);
  EXPECT_DOUBLE_EQ(f.sample_time_s, 0.05);
  EXPECT_DOUBLE_EQ(f.trajectory.sample_time_s, 0.05);
  EXPECT_EQ(f.trajectory.samples.size(), 41u);
  for (double bad : {0.0, -0.1, std::nan(""), double(INFINITY)}) {
    const auto e = expect_format_error([&] { parse_trajectory_json(doc(kStraight), kFile, bad); });
    EXPECT_EQ(e.where(), "sample time override");
    EXPECT_TRUE(contains(e.reason(), "must be > 0 and finite")) << e.reason();
  }
}

TEST(TrajectoryFile, AllSegmentTypes) {
  const TrajectoryFile f =
      parse_trajectory_json(doc(segments(R"({"type": "straight", "v_mps": 0.2, "distance_m": 1},
                      {"type": "arc", "v_mps": 0.1, "omega_radps": 0.1, "duration_s": 5},
                      {"type": "turn", "angle_deg": -90, "rate_radps": 0.5},
                      {"type": "turn", "angle_rad": 1.0, "rate_radps": 1.0},
                      {"type": "heading_change", "delta_rad": 0.5},
                      {"type": "straight", "v_mps": -0.1, "duration_s": 1})")),
                            kFile);
  const auto& s = f.trajectory.samples;
  // 5 s straight + 5 s arc + pi s turn + 1 s turn + 1 s straight
  EXPECT_NEAR(s.back().t_s, 12.0 + kPi, 0.1 + 1e-9);
  EXPECT_NEAR(s[50].x_m, 1.0, 1e-9);  // the straight by distance lasts 1 / 0.2 = 5 s
  EXPECT_NEAR(s.back().theta_rad, 0.5 - kPi / 2 + 1.0 + 0.5, 1e-9);
  EXPECT_NEAR(s.back().v_mps, -0.1, 1e-12);
}

TEST(TrajectoryFile, ArcSequence) {
  const TrajectoryFile f = parse_trajectory_json(
      doc(R"({"type": "arc_sequence", "v_mps": 0.2, "rows": [{"until_s": 1, "omega_radps": 0.5}, {"until_s": 2.5, "omega_radps": -0.5}]})",
          R"("reference_start": {"x_m": 0, "y_m": 0, "theta_rad": -0.2})"),
      kFile);
  const auto& s = f.trajectory.samples;
  ASSERT_EQ(s.size(), 26u);
  EXPECT_NEAR(s.front().theta_rad, -0.2, 1e-12);
  EXPECT_NEAR(s.back().t_s, 2.5, 1e-9);
  EXPECT_NEAR(s.back().theta_rad, -0.2 + 0.5 - 0.75, 1e-9);
  EXPECT_NEAR(s[5].omega_radps, 0.5, 1e-12);
  EXPECT_NEAR(s[20].omega_radps, -0.5, 1e-12);
}

TEST(TrajectoryFile, CircleForwardAndReverse) {
  const std::string circle =
      R"({"type": "circle", "center_x_m": 0, "center_y_m": 1, "radius_m": 1, "rate_radps": 0.1, "phase_deg": -90, "duration_s": 10)";
  const TrajectoryFile fwd = parse_trajectory_json(doc(circle + "}"), kFile);
  const TrajectoryFile rev = parse_trajectory_json(doc(circle + R"(, "direction": "reverse"})"), kFile);
  ASSERT_EQ(fwd.trajectory.samples.size(), 101u);
  const auto& a = fwd.trajectory.samples.front();
  const auto& b = rev.trajectory.samples.front();
  EXPECT_NEAR(a.x_m, 0.0, 1e-12);
  EXPECT_NEAR(a.y_m, 0.0, 1e-12);
  EXPECT_NEAR(a.v_mps, 0.1, 1e-12);
  EXPECT_NEAR(a.omega_radps, 0.1, 1e-12);
  EXPECT_NEAR(a.theta_rad, 0.0, 1e-12);
  EXPECT_NEAR(b.v_mps, -0.1, 1e-12);
  EXPECT_NEAR(b.omega_radps, 0.1, 1e-12);
  EXPECT_NEAR(std::remainder(b.theta_rad - kPi, 2 * kPi), 0.0, 1e-12);
}

TEST(TrajectoryFile, CirclePlacementFromReferenceStart) {
  const std::string circle =
      R"({"type": "circle", "center_x_m": 0, "center_y_m": 0, "radius_m": 1, "rate_radps": 0.1, "duration_s": 1})";
  const TrajectoryFile f = parse_trajectory_json(
      doc(circle, R"("reference_start": {"x_m": 5, "y_m": 0, "theta_deg": 90})"), kFile);
  // The curve starts at (1, 0) in its frame; rotated by 90 degrees and shifted by (5, 0): (5, 1).
  EXPECT_NEAR(f.trajectory.samples.front().x_m, 5.0, 1e-12);
  EXPECT_NEAR(f.trajectory.samples.front().y_m, 1.0, 1e-12);
}

TEST(TrajectoryFile, Lissajous) {
  const TrajectoryFile f = parse_trajectory_json(
      doc(R"({"type": "lissajous", "center_x_m": 0, "center_y_m": 0, "ax_m": 1, "ay_m": 0.5, "fx_radps": 0.1, "fy_radps": 0.2, "duration_s": 5})"),
      kFile);
  ASSERT_EQ(f.trajectory.samples.size(), 51u);
  EXPECT_NEAR(f.trajectory.samples.front().theta_rad, kPi / 4, 1e-12);
  EXPECT_NEAR(f.trajectory.samples.front().v_mps, std::hypot(0.1, 0.1), 1e-12);
}

TEST(TrajectoryFile, Expression) {
  const TrajectoryFile f = parse_trajectory_json(
      doc(R"j({"type": "expression", "x": "0.1 * t", "y": "0.3 * sin(0.2 * t)", "t_start_s": 1, "t_end_s": 3})j"),
      kFile);
  const auto& s = f.trajectory.samples;
  ASSERT_EQ(s.size(), 21u);
  EXPECT_NEAR(s.front().t_s, 0.0, 1e-12);  // sample times start at 0
  EXPECT_NEAR(s.front().x_m, 0.1, 1e-9);
  EXPECT_NEAR(s.front().y_m, 0.3 * std::sin(0.2), 1e-9);
  EXPECT_NEAR(s.front().v_mps, std::hypot(0.1, 0.06 * std::cos(0.2)), 1e-7);
}

TEST(TrajectoryFile, TableRelativeToTheJsonFile) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  QDir(dir.path()).mkdir("data");
  test::write_file(dir, "data/line.csv", "t,x,y\n0,0,0\n1,0.1,0\n2,0.2,0\n3,0.3,0\n");
  const std::string json = test::write_file(
      dir, "table.json", doc(R"({"type": "table", "file": "data/line.csv", "direction": "forward"})"));
  const TrajectoryFile f = load_trajectory_file(json);
  ASSERT_EQ(f.trajectory.samples.size(), 31u);
  EXPECT_NEAR(f.trajectory.samples[15].x_m, 0.15, 1e-12);
  EXPECT_NEAR(f.trajectory.samples[15].v_mps, 0.1, 1e-12);

  // A missing table names the "file" field and carries the CSV reader's message.
  const std::string missing =
      test::write_file(dir, "missing.json", doc(R"({"type": "table", "file": "nope.csv"})"));
  const auto e = expect_format_error([&] { load_trajectory_file(missing); });
  EXPECT_EQ(e.file(), missing);
  EXPECT_EQ(e.where(), "$.path.file");
  EXPECT_TRUE(contains(e.reason(), "nope.csv: cannot open file")) << e.reason();

  // A bad table names the CSV line.
  test::write_file(dir, "bad.csv", "t,x,y\n0,0,0\n1,zero,0\n2,0.2,0\n");
  const std::string bad = test::write_file(dir, "bad.json", doc(R"({"type": "table", "file": "bad.csv"})"));
  const auto e2 = expect_format_error([&] { load_trajectory_file(bad); });
  EXPECT_EQ(e2.where(), "$.path.file");
  EXPECT_TRUE(contains(e2.reason(), "bad.csv: line 3: column 'x'")) << e2.reason();
}

// ---- errors ------------------------------------------------------------------------------------

TEST(TrajectoryFileErrors, FileNotFound) {
  const auto e = expect_format_error([] { load_trajectory_file("/no/such/file.json"); });
  EXPECT_EQ(e.file(), "/no/such/file.json");
  EXPECT_ERROR_AT(e, "", "cannot open file");
}

TEST(TrajectoryFileErrors, SyntaxErrorGivesLineAndColumn) {
  const auto e = error_of(
      "{\n  \"format\": \"trackstation.trajectory\",\n  \"version\": 1,\n  \"path\": {\"type\" "
      "\"segments\"}\n}");
  EXPECT_EQ(e.file(), kFile);
  EXPECT_EQ(e.where(), "line 4, column 20");
  EXPECT_TRUE(contains(e.reason(), "not valid JSON")) << e.reason();
  EXPECT_TRUE(contains(e.what(), "test.json: line 4, column 20: not valid JSON")) << e.what();
}

TEST(TrajectoryFileErrors, EmptyAndNonObjectDocuments) {
  // Qt reports where its parser stopped, which can be just after the offending character.
  EXPECT_TRUE(contains(error_of("").where(), "line 1, column ")) << error_of("").where();
  EXPECT_ERROR_AT(error_of("[]"), "$", "must be a JSON object");
  EXPECT_TRUE(contains(error_of("42").where(), "line 1, column "))
      << error_of("42").where();  // not a document
}

TEST(TrajectoryFileErrors, FormatAndVersion) {
  EXPECT_ERROR_AT(error_of(R"({"version": 1, "path": {}})"), "$.format", "missing required field 'format'");
  EXPECT_ERROR_AT(error_of(R"({"format": "trackstation.robot_profile", "version": 1})"), "$.format",
                  "format is 'trackstation.robot_profile', expected 'trackstation.trajectory'");
  EXPECT_ERROR_AT(error_of(R"({"format": 3, "version": 1})"), "$.format", "expected a string, got a number");
  EXPECT_ERROR_AT(error_of(R"({"format": "trackstation.trajectory", "path": {}})"), "$.version",
                  "missing required field 'version'");
  EXPECT_ERROR_AT(error_of(R"({"format": "trackstation.trajectory", "version": 2, "path": {}})"), "$.version",
                  "unsupported version 2 (this build reads 1)");
  EXPECT_ERROR_AT(error_of(R"({"format": "trackstation.trajectory", "version": 1.5, "path": {}})"),
                  "$.version", "unsupported version 1.5 (this build reads 1)");
  EXPECT_ERROR_AT(error_of(R"({"format": "trackstation.trajectory", "version": "1", "path": {}})"),
                  "$.version", "expected a number, got a string");
}

TEST(TrajectoryFileErrors, TopLevel) {
  EXPECT_ERROR_AT(error_of(R"({"format": "trackstation.trajectory", "version": 1})"), "$.path",
                  "missing required field 'path'");
  EXPECT_ERROR_AT(error_of(doc("[]")), "$.path", "expected an object, got an array");
  EXPECT_ERROR_AT(error_of(doc(kStraight, R"("nmae": "x")")), "$.nmae", "unknown field 'nmae'");
  EXPECT_ERROR_AT(error_of(doc(kStraight, R"("name": 5)")), "$.name", "expected a string, got a number");
  EXPECT_ERROR_AT(error_of(doc(kStraight, R"("sample_time_s": 0)")), "$.sample_time_s",
                  "must be > 0 (got 0)");
  EXPECT_ERROR_AT(error_of(doc(kStraight, R"("sample_time_s": -0.1)")), "$.sample_time_s", "must be > 0");
  EXPECT_ERROR_AT(error_of(doc(kStraight, R"("sample_time_s": null)")), "$.sample_time_s",
                  "expected a number, got null");
}

TEST(TrajectoryFileErrors, Poses) {
  EXPECT_ERROR_AT(error_of(doc(kStraight, R"("reference_start": {"x_m": 0, "y_m": 0})")), "$.reference_start",
                  "give 'theta_rad' or 'theta_deg'");
  EXPECT_ERROR_AT(
      error_of(doc(kStraight, R"("reference_start": {"x_m": 0, "y_m": 0, "theta_rad": 0, "theta_deg": 0})")),
      "$.reference_start.theta_deg", "not both");
  EXPECT_ERROR_AT(error_of(doc(kStraight, R"("robot_initial": {"x_m": 0, "theta_rad": 0})")),
                  "$.robot_initial.y_m", "missing required field 'y_m'");
  EXPECT_ERROR_AT(
      error_of(doc(kStraight, R"("robot_initial": {"x_m": 0, "y_m": 0, "theta_rad": 0, "z_m": 1})")),
      "$.robot_initial.z_m", "unknown field 'z_m'");
  EXPECT_ERROR_AT(error_of(doc(kStraight, R"("robot_initial": [0, 0, 0])")), "$.robot_initial",
                  "expected an object, got an array");
}

TEST(TrajectoryFileErrors, PathType) {
  EXPECT_ERROR_AT(error_of(doc(R"({"segments": []})")), "$.path.type", "missing required field 'type'");
  EXPECT_ERROR_AT(
      error_of(doc(R"({"type": "spline"})")), "$.path.type",
      "unknown path type 'spline' (accepted: segments, arc_sequence, circle, lissajous, expression, table)");
}

TEST(TrajectoryFileErrors, Segments) {
  EXPECT_ERROR_AT(error_of(doc(R"({"type": "segments"})")), "$.path.segments",
                  "missing required field 'segments'");
  EXPECT_ERROR_AT(error_of(doc(R"({"type": "segments", "segments": {}})")), "$.path.segments",
                  "expected an array, got an object");
  EXPECT_ERROR_AT(error_of(doc(segments(""))), "$.path.segments", "must contain at least one segment");
  EXPECT_ERROR_AT(error_of(doc(segments("3"))), "$.path.segments[0]", "expected an object, got a number");
  EXPECT_ERROR_AT(error_of(doc(R"({"type": "segments", "segments": [], "extra": 1})")), "$.path.extra",
                  "unknown field 'extra'");
  const std::string ok = R"({"type": "straight", "v_mps": 0.1, "duration_s": 1}, )";
  EXPECT_ERROR_AT(error_of(doc(segments(ok + R"({"type": "wiggle"})"))), "$.path.segments[1].type",
                  "unknown segment type 'wiggle' (accepted: straight, arc, turn, heading_change)");
  EXPECT_ERROR_AT(error_of(doc(segments(ok + ok + R"({"type": "straight", "v_mps": 0.1, "duration_s": 0})"))),
                  "$.path.segments[2].duration_s", "must be > 0 (got 0)");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "straight", "v_mps": 0.1, "durtion_s": 20})"))),
                  "$.path.segments[0].durtion_s", "unknown field 'durtion_s'");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "straight", "duration_s": 20})"))),
                  "$.path.segments[0].v_mps", "missing required field 'v_mps'");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "straight", "v_mps": "fast", "duration_s": 20})"))),
                  "$.path.segments[0].v_mps", "expected a number, got a string");
  EXPECT_ERROR_AT(
      error_of(doc(segments(R"({"type": "straight", "v_mps": 0.1, "duration_s": 1, "distance_m": 1})"))),
      "$.path.segments[0].distance_m", "give either 'duration_s' or 'distance_m', not both");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "straight", "v_mps": 0.1})"))), "$.path.segments[0]",
                  "give 'duration_s' or 'distance_m'");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "straight", "v_mps": 0.1, "distance_m": -1})"))),
                  "$.path.segments[0].distance_m", "must be > 0 (got -1)");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "straight", "v_mps": 0, "distance_m": 1})"))),
                  "$.path.segments[0].v_mps", "must not be zero");
  EXPECT_ERROR_AT(
      error_of(doc(segments(R"({"type": "arc", "v_mps": 0.1, "omega_radps": 0.1, "duration_s": -3})"))),
      "$.path.segments[0].duration_s", "must be > 0 (got -3)");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "arc", "v_mps": 0.1, "duration_s": 3})"))),
                  "$.path.segments[0].omega_radps", "missing required field");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "turn", "angle_deg": 90, "rate_radps": 0})"))),
                  "$.path.segments[0].rate_radps", "must be > 0 (got 0)");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "turn", "angle_deg": 90, "rate_radps": -1})"))),
                  "$.path.segments[0].rate_radps", "must be > 0");
  EXPECT_ERROR_AT(
      error_of(doc(segments(R"({"type": "turn", "angle_deg": 90, "angle_rad": 1, "rate_radps": 1})"))),
      "$.path.segments[0].angle_deg", "not both");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "turn", "rate_radps": 1})"))), "$.path.segments[0]",
                  "give 'angle_rad' or 'angle_deg'");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "turn", "angle_rad": 0, "rate_radps": 1})"))),
                  "$.path.segments[0].angle_rad", "must not be zero");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "heading_change"})"))), "$.path.segments[0]",
                  "give 'delta_rad' or 'delta_deg'");
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "heading_change", "delta_deg": 90, "v_mps": 1})"))),
                  "$.path.segments[0].v_mps", "unknown field 'v_mps' (accepted: type, delta_rad, delta_deg)");
}

TEST(TrajectoryFileErrors, ArcSequence) {
  const auto seq = [](const std::string& rows) {
    return doc(R"({"type": "arc_sequence", "v_mps": 0.2, "rows": [)" + rows + "]}");
  };
  EXPECT_ERROR_AT(error_of(seq("")), "$.path.rows", "must contain at least one row");
  EXPECT_ERROR_AT(error_of(seq(R"({"until_s": 0, "omega_radps": 0.1})")), "$.path.rows[0].until_s",
                  "must be > 0 (got 0)");
  EXPECT_ERROR_AT(
      error_of(seq(R"({"until_s": 15, "omega_radps": 0.1}, {"until_s": 15, "omega_radps": 0.2})")),
      "$.path.rows[1].until_s", "must be greater than the previous row's until_s (15), got 15");
  EXPECT_ERROR_AT(
      error_of(seq(
          R"({"until_s": 15, "omega_radps": 0.1}, {"until_s": 27, "omega_radps": 0.2}, {"until_s": 20, "omega_radps": 0})")),
      "$.path.rows[2].until_s", "must be greater than the previous row's until_s (27), got 20");
  EXPECT_ERROR_AT(error_of(seq(R"({"until_s": 15, "omgea_radps": 0.1})")), "$.path.rows[0].omgea_radps",
                  "unknown field 'omgea_radps'");
  EXPECT_ERROR_AT(error_of(doc(R"({"type": "arc_sequence", "rows": [{"until_s": 1, "omega_radps": 0}]})")),
                  "$.path.v_mps", "missing required field 'v_mps'");
}

TEST(TrajectoryFileErrors, Circle) {
  const auto circle = [](const std::string& fields) {
    return doc(R"({"type": "circle", "center_x_m": 0, "center_y_m": 0, )" + fields + "}");
  };
  EXPECT_ERROR_AT(error_of(circle(R"("radius_m": 0, "rate_radps": 0.1, "duration_s": 10)")),
                  "$.path.radius_m", "must be > 0 (got 0)");
  EXPECT_ERROR_AT(error_of(circle(R"("radius_m": -1, "rate_radps": 0.1, "duration_s": 10)")),
                  "$.path.radius_m", "must be > 0");
  EXPECT_ERROR_AT(error_of(circle(R"("radius_m": 1, "rate_radps": 0, "duration_s": 10)")),
                  "$.path.rate_radps", "must not be zero");
  EXPECT_ERROR_AT(error_of(circle(R"("radius_m": 1, "rate_radps": 0.1, "duration_s": 0)")),
                  "$.path.duration_s", "must be > 0");
  EXPECT_ERROR_AT(error_of(circle(R"("radius_m": 1, "rate_radps": 0.1)")), "$.path.duration_s",
                  "missing required field");
  EXPECT_ERROR_AT(
      error_of(circle(R"("radius_m": 1, "rate_radps": 0.1, "duration_s": 1, "direction": "backwards")")),
      "$.path.direction", "unknown direction 'backwards' (accepted: forward, reverse)");
  EXPECT_ERROR_AT(
      error_of(
          circle(R"("radius_m": 1, "rate_radps": 0.1, "duration_s": 1, "phase_rad": 0, "phase_deg": 0)")),
      "$.path.phase_deg", "not both");
  EXPECT_ERROR_AT(error_of(circle(R"("radius": 1, "rate_radps": 0.1, "duration_s": 1)")), "$.path.radius",
                  "unknown field 'radius'");
}

TEST(TrajectoryFileErrors, Lissajous) {
  const auto liss = [](const std::string& fields) {
    return doc(R"({"type": "lissajous", "center_x_m": 0, "center_y_m": 0, "ax_m": 1, "ay_m": 0.5, )" +
               fields + "}");
  };
  EXPECT_ERROR_AT(error_of(liss(R"("fx_radps": 0, "fy_radps": 0.2, "duration_s": 10)")), "$.path.fx_radps",
                  "must not be zero");
  EXPECT_ERROR_AT(error_of(liss(R"("fx_radps": 0.1, "fy_radps": 0.2, "duration_s": -10)")),
                  "$.path.duration_s", "must be > 0");
  EXPECT_ERROR_AT(error_of(liss(R"("fx_radps": 0.1, "duration_s": 10)")), "$.path.fy_radps",
                  "missing required field");
}

TEST(TrajectoryFileErrors, Expression) {
  const auto expr = [](const std::string& fields) {
    return doc(R"({"type": "expression", )" + fields + "}");
  };
  {
    const auto e = error_of(expr(R"("x": "0.1 * t +", "y": "0", "t_end_s": 10)"));
    EXPECT_EQ(e.where(), "$.path.x") << e.what();
    EXPECT_FALSE(e.reason().empty());
  }
  {
    const auto e = error_of(expr(R"("x": "t", "y": "sin(", "t_end_s": 10)"));
    EXPECT_EQ(e.where(), "$.path.y") << e.what();
  }
  EXPECT_EQ(error_of(expr(R"j("x": "t", "y": "foo(t)", "t_end_s": 10)j")).where(), "$.path.y");
  EXPECT_ERROR_AT(error_of(expr(R"("x": "", "y": "t", "t_end_s": 10)")), "$.path.x", "expression is empty");
  EXPECT_ERROR_AT(error_of(expr(R"("x": 1, "y": "t", "t_end_s": 10)")), "$.path.x",
                  "expected a string, got a number");
  EXPECT_ERROR_AT(error_of(expr(R"("x": "t", "y": "t", "t_start_s": 5, "t_end_s": 5)")), "$.path.t_end_s",
                  "must be greater than t_start_s (5), got 5");
  EXPECT_ERROR_AT(error_of(expr(R"("x": "t", "y": "t")")), "$.path.t_end_s", "missing required field");
}

TEST(TrajectoryFileErrors, Table) {
  EXPECT_ERROR_AT(error_of(doc(R"({"type": "table"})")), "$.path.file", "missing required field 'file'");
  EXPECT_ERROR_AT(error_of(doc(R"({"type": "table", "file": ""})")), "$.path.file", "must not be empty");
  EXPECT_ERROR_AT(error_of(doc(R"({"type": "table", "file": "x.csv", "columns": 3})")), "$.path.columns",
                  "unknown field 'columns'");
}

TEST(TrajectoryFileErrors, AbsurdSampleCountIsRefused) {
  EXPECT_ERROR_AT(error_of(doc(segments(R"({"type": "straight", "v_mps": 0.1, "duration_s": 1e9})"))),
                  "$.path", "samples");
}

TEST(TrajectoryFileErrors, CoreRejectionsBecomeFormatErrorsAtPath) {
  // Finite at t_start (so the expression itself is accepted) but not at t = 1 s: the core sampler
  // throws std::invalid_argument, which the reader reports at $.path.
  EXPECT_ERROR_AT(
      error_of(
          doc(R"j({"type": "expression", "x": "t", "y": "sqrt(1 - t)", "t_start_s": 0, "t_end_s": 3})j")),
      "$.path", "not finite");
}

// The expression form's numerical derivatives (five-point stencils, step 1e-3 s) on a circle of
// radius 1 m at 0.1 rad/s; quoted in docs/file-formats.md.
TEST(TrajectoryFile, ExpressionDerivativeAccuracy) {
  const TrajectoryFile f = parse_trajectory_json(
      doc(R"j({"type": "expression", "x": "cos(0.1 * t)", "y": "sin(0.1 * t)", "t_end_s": 62.8})j",
          R"("sample_time_s": 0.02)"),
      kFile);
  double dv = 0, dw = 0;
  for (const auto& s : f.trajectory.samples) {
    dv = std::max(dv, std::abs(s.v_mps - 0.1));
    dw = std::max(dw, std::abs(s.omega_radps - 0.1));
  }
  std::printf("[accuracy] expression circle: max |dv| = %.2e m/s, max |domega| = %.2e rad/s\n", dv, dw);
  EXPECT_LT(dv, 1e-10);
  EXPECT_LT(dw, 1e-6);
}

}  // namespace
}  // namespace ts::formats
