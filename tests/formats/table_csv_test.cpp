// The sampled CSV table, and how accurately the derivative-free form reproduces a circle.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "test_support.hpp"
#include "trackstation/formats/trajectory_file.hpp"

namespace ts::formats {
namespace {

using test::contains;
using test::expect_format_error;

const std::string kFile = "table.csv";

FormatError error_of(const std::string& csv) {
  return expect_format_error([&] { parse_table_csv(csv, kFile); });
}

TEST(TableCsv, ShortForm) {
  const core::TableCurve c = parse_table_csv("t,x,y\n0,0,0\n1,1,0\n2,2,0\n", kFile);
  EXPECT_FALSE(c.has_derivatives());
  EXPECT_DOUBLE_EQ(c.t_start_s(), 0.0);
  EXPECT_DOUBLE_EQ(c.t_end_s(), 2.0);
  EXPECT_NEAR(c.evaluate(1.5).x_m, 1.5, 1e-12);
  EXPECT_NEAR(c.evaluate(1.5).dx_mps, 1.0, 1e-12);
}

TEST(TableCsv, LongFormWithCommentsBlanksSpacesAndCrLf) {
  const std::string csv =
      "\xEF\xBB\xBF# a comment\r\n"
      "\r\n"
      "  t , x , y , dx , dy , ddx , ddy \r\n"
      "0, 0, 0, 1, 0, 0, 0\r\n"
      "   # indented comment\r\n"
      "1, 1, 0.5, 1, 1, 0, 0\r\n"
      "\n"
      "2.5, +2.5, 2e0, 1, 1, 0, 0\r\n";
  const core::TableCurve c = parse_table_csv(csv, kFile);
  EXPECT_TRUE(c.has_derivatives());
  EXPECT_DOUBLE_EQ(c.t_end_s(), 2.5);
  EXPECT_NEAR(c.evaluate(1.0).y_m, 0.5, 1e-12);
  EXPECT_NEAR(c.evaluate(1.0).dy_mps, 1.0, 1e-12);
  EXPECT_NEAR(c.evaluate(2.5).x_m, 2.5, 1e-12);
}

TEST(TableCsvErrors, Header) {
  EXPECT_ERROR_AT(error_of(""), "", "no header line");
  EXPECT_ERROR_AT(error_of("# only a comment\n\n"), "", "no header line");
  EXPECT_ERROR_AT(error_of("# c\nt,y,x\n0,0,0\n"), "line 2",
                  "the header must be 't,x,y' or 't,x,y,dx,dy,ddx,ddy' (got 't,y,x')");
  EXPECT_ERROR_AT(error_of("t,x,y,dx,dy\n"), "line 1", "the header must be");
  EXPECT_ERROR_AT(error_of("0,0,0\n1,1,1\n"), "line 1", "the header must be");
  EXPECT_ERROR_AT(error_of("T,X,Y\n"), "line 1", "the header must be");
}

TEST(TableCsvErrors, Rows) {
  const std::string h = "t,x,y\n";
  EXPECT_ERROR_AT(error_of(h + "0,0,0\n1,1\n"), "line 3", "expected 3 columns, got 2");
  EXPECT_ERROR_AT(error_of(h + "0,0,0,0\n"), "line 2", "expected 3 columns, got 4");
  EXPECT_ERROR_AT(error_of(h + "0,0,0\n1,abc,0\n"), "line 3", "column 'x': 'abc' is not a number");
  EXPECT_ERROR_AT(error_of(h + "0,0,0\n1,1,2m\n"), "line 3", "column 'y': '2m' is not a number");
  EXPECT_ERROR_AT(error_of(h + "0,0,\n"), "line 2", "column 'y': empty value");
  EXPECT_ERROR_AT(error_of(h + "0,0,0\n1,nan,0\n"), "line 3", "column 'x': must be a finite number");
  EXPECT_ERROR_AT(error_of(h + "0,0,0\n1,0,-inf\n"), "line 3", "column 'y': must be a finite number");
  EXPECT_ERROR_AT(error_of(h + "0,0,0\n1,1e999,0\n"), "line 3", "column 'x': '1e999' is out of range");
  EXPECT_ERROR_AT(error_of(h + "0,0,0\n1,1,1\n1,2,2\n"), "line 4",
                  "column 't': t must be strictly increasing (previous row 1, this row 1)");
  EXPECT_ERROR_AT(error_of(h + "# c\n0,0,0\n\n2,1,1\n1,2,2\n"), "line 6",
                  "column 't': t must be strictly increasing");
  EXPECT_ERROR_AT(error_of("t,x,y,dx,dy,ddx,ddy\n0,0,0,1,0,0,0\n1,1,0,1,0,zz,0\n"), "line 3", "column 'ddx'");
  EXPECT_ERROR_AT(error_of("t,x,y,dx,dy,ddx,ddy\n0,0,0,1,0,0\n"), "line 2", "expected 7 columns, got 6");
}

TEST(TableCsvErrors, ColumnCountComesBeforeABadValue) {
  // The line is judged by its column count first, whichever field holds the bad value.
  const std::string h = "t,x,y\n0,0,0\n";
  EXPECT_ERROR_AT(error_of(h + "1,abc,0,0\n"), "line 3", "expected 3 columns, got 4");
  EXPECT_ERROR_AT(error_of(h + "1,,\n"), "line 3", "column 'x': empty value");
  EXPECT_ERROR_AT(error_of(h + "zz\n"), "line 3", "expected 3 columns, got 1");
  EXPECT_ERROR_AT(error_of(h + "zz,1,2,\n"), "line 3", "expected 3 columns, got 4");
  EXPECT_ERROR_AT(error_of(h + "1, 2 ,x y\n"), "line 3", "column 'y': 'x y' is not a number");
  EXPECT_ERROR_AT(error_of(h + "1,2,3 4\n"), "line 3", "column 'y': '3 4' is not a number");
}

/// A long table with comments, blank lines and CRLF ends, row k at t = k / 8 (exact in binary).
std::string long_table(std::size_t rows, std::size_t bad_row, const std::string& bad_value) {
  std::string csv = "# generated\r\nt,x,y,dx,dy,ddx,ddy\r\n";
  for (std::size_t k = 0; k < rows; ++k) {
    if (k % 1000 == 999) csv += "# every thousandth row a comment\r\n\r\n";
    char line[200];
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,1,-2.5e-3,+0,0\r\n", static_cast<double>(k) / 8.0,
                  std::sin(0.001 * static_cast<double>(k)), -1.0 / (1.0 + static_cast<double>(k)));
    std::string text = line;
    if (k == bad_row) text.replace(text.find(",1,"), 3, "," + bad_value + ",");
    csv += text;
  }
  return csv;
}

TEST(TableCsv, LongTableIsReadExactly) {
  const core::TableCurve c = parse_table_csv(long_table(20000, 20000, ""), kFile);
  EXPECT_EQ(c.t_end_s(), 19999.0 / 8.0);
  for (std::size_t k : {0u, 1u, 998u, 999u, 1000u, 12345u, 19999u}) {
    const double t = static_cast<double>(k) / 8.0;
    const core::CurvePoint p = c.evaluate(t);
    EXPECT_EQ(p.x_m, std::sin(0.001 * static_cast<double>(k))) << k;  // %.17g round-trips
    EXPECT_EQ(p.y_m, -1.0 / (1.0 + static_cast<double>(k))) << k;
    EXPECT_EQ(p.dy_mps, -2.5e-3) << k;
  }
}

TEST(TableCsvErrors, BadValueDeepInALongTableNamesItsLine) {
  // Row k sits on line 3 + k + 2 * (comment blocks before it).
  const std::size_t k = 15678;
  const std::size_t line = 3 + k + 2 * ((k + 1) / 1000);
  EXPECT_ERROR_AT(error_of(long_table(20000, k, "1.0.0")), "line " + std::to_string(line),
                  "column 'dx': '1.0.0' is not a number");
  EXPECT_ERROR_AT(error_of(long_table(20000, k, "1e400")), "line " + std::to_string(line),
                  "column 'dx': '1e400' is out of range");
  EXPECT_ERROR_AT(error_of(long_table(20000, k, "1,2")), "line " + std::to_string(line),
                  "expected 7 columns, got 8");
}

TEST(TableCsvErrors, TooFewRows) {
  EXPECT_ERROR_AT(error_of("t,x,y\n"), "", "the table has 0 data rows, at least 3 are needed");
  EXPECT_ERROR_AT(error_of("t,x,y\n0,0,0\n1,1,1\n# end\n"), "line 3",
                  "the table has 2 data rows, at least 3");
}

TEST(TableCsvErrors, FileNotFound) {
  const auto e = expect_format_error([] { load_table_csv("/no/such/table.csv"); });
  EXPECT_EQ(e.file(), "/no/such/table.csv");
  EXPECT_ERROR_AT(e, "", "cannot open file");
  const auto e2 = expect_format_error([] { trajectory_from_table_csv("/no/such/table.csv", 0.1); });
  EXPECT_ERROR_AT(e2, "", "cannot open file");
}

TEST(TableCsv, LoadedFromAFile) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const std::string good = test::write_file(dir, "good.csv", "t,x,y\n0,0,0\n1,0.5,0\n2,1,0.25\n");
  const core::TableCurve c = load_table_csv(good);
  EXPECT_EQ(c.t_end_s(), 2.0);
  EXPECT_EQ(c.evaluate(2.0).y_m, 0.25);
  // Errors name the file and the line, mapped or read.
  const std::string bad = test::write_file(dir, "bad.csv", "t,x,y\n0,0,0\n1,0.5,0\n2,1,0.2.5\n");
  const auto e = expect_format_error([&] { load_table_csv(bad); });
  EXPECT_EQ(e.file(), bad);
  EXPECT_ERROR_AT(e, "line 4", "column 'y': '0.2.5' is not a number");
  const std::string empty = test::write_file(dir, "empty.csv", "");
  EXPECT_ERROR_AT(expect_format_error([&] { load_table_csv(empty); }), "", "no header line");
  EXPECT_ERROR_AT(expect_format_error([&] { load_table_csv(dir.path().toStdString()); }), "", "cannot");
}

TEST(TableCsv, TrajectoryFromTableCsv) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const std::string path = test::write_file(dir, "line.csv", "t,x,y\n0,0,0\n2,0.2,0.2\n4,0.4,0.4\n");
  const core::Trajectory t = trajectory_from_table_csv(path, 0.1);
  EXPECT_EQ(t.name, "line");
  EXPECT_DOUBLE_EQ(t.sample_time_s, 0.1);
  ASSERT_EQ(t.samples.size(), 41u);
  EXPECT_NEAR(t.samples[10].x_m, 0.1, 1e-12);
  EXPECT_NEAR(t.samples[10].theta_rad, std::numbers::pi / 4, 1e-12);
  EXPECT_NEAR(t.samples[10].v_mps, 0.1 * std::sqrt(2.0), 1e-12);  // forward
  EXPECT_FALSE(t.robot_initial.has_value());
  EXPECT_ERROR_AT(expect_format_error([&] { trajectory_from_table_csv(path, 0.0); }), "",
                  "sample time must be > 0");
}

// ---- accuracy of the derivative-free form ------------------------------------------------------
//
// A circle of radius R = 1 m at w = 0.1 rad/s (v = 0.1 m/s, omega = 0.1 rad/s) tabulated as
// t,x,y only, every h seconds, for one lap (2 pi / w = 62.83 s). The trajectory is sampled at
// 0.02 s, so between the table rows too, and v_r, omega_r and the position are compared with the
// analytic values. "Interior" excludes the first and last 5 s. The numbers are quoted in
// docs/file-formats.md ("Derivatives when the table has none").

struct Accuracy {
  double interior_position_m{0}, interior_v_mps{0}, interior_theta_rad{0}, interior_omega_radps{0};
  double end_position_m{0}, end_v_mps{0}, end_theta_rad{0}, end_omega_radps{0};
  // max |omega_r error| by distance d from the nearer end: d < 0.5 s, < 1 s, < 2 s, < 5 s.
  double omega_by_band[4]{0, 0, 0, 0};
};

Accuracy measure_circle(double h_s, bool with_derivatives) {
  constexpr double R = 1.0;
  constexpr double w = 0.1;
  const double lap = 2.0 * std::numbers::pi / w;
  std::ostringstream csv;
  csv.precision(17);
  csv << (with_derivatives ? "t,x,y,dx,dy,ddx,ddy\n" : "t,x,y\n");
  const int rows = static_cast<int>(std::floor(lap / h_s + 1e-9));
  for (int k = 0; k <= rows; ++k) {
    const double t = k * h_s;
    csv << t << ',' << R * std::cos(w * t) << ',' << R * std::sin(w * t);
    if (with_derivatives) {
      csv << ',' << -R * w * std::sin(w * t) << ',' << R * w * std::cos(w * t) << ','
          << -R * w * w * std::cos(w * t) << ',' << -R * w * w * std::sin(w * t);
    }
    csv << '\n';
  }
  const core::TableCurve curve = parse_table_csv(csv.str(), "circle.csv");
  const core::Trajectory traj = core::sample_curve(curve, 0.02, core::DrivingDirection::kForward);
  const double t_end = rows * h_s;
  Accuracy a;
  for (const auto& s : traj.samples) {
    const double dp = std::hypot(s.x_m - R * std::cos(w * s.t_s), s.y_m - R * std::sin(w * s.t_s));
    const double dv = std::abs(s.v_mps - R * w);
    const double dth =
        std::abs(std::remainder(s.theta_rad - (w * s.t_s + std::numbers::pi / 2), 2 * std::numbers::pi));
    const double dw = std::abs(s.omega_radps - w);
    const double d_end = std::min(s.t_s, t_end - s.t_s);
    if (d_end >= 5.0) {
      a.interior_position_m = std::max(a.interior_position_m, dp);
      a.interior_v_mps = std::max(a.interior_v_mps, dv);
      a.interior_theta_rad = std::max(a.interior_theta_rad, dth);
      a.interior_omega_radps = std::max(a.interior_omega_radps, dw);
    }
    a.end_position_m = std::max(a.end_position_m, dp);
    a.end_v_mps = std::max(a.end_v_mps, dv);
    a.end_theta_rad = std::max(a.end_theta_rad, dth);
    a.end_omega_radps = std::max(a.end_omega_radps, dw);
    const double bands[4] = {0.5, 1.0, 2.0, 5.0};
    for (int b = 0; b < 4; ++b) {
      if (d_end < bands[b] && (b == 0 || d_end >= bands[b - 1]))
        a.omega_by_band[b] = std::max(a.omega_by_band[b], dw);
    }
  }
  return a;
}

void print(const char* label, double h, const Accuracy& a) {
  std::printf(
      "[accuracy] %-18s h=%-4g interior (>= 5 s from the ends): |dp|=%.2e m |dv|=%.2e m/s |dtheta|=%.2e rad "
      "|domega|=%.2e rad/s\n",
      label, h, a.interior_position_m, a.interior_v_mps, a.interior_theta_rad, a.interior_omega_radps);
  std::printf(
      "[accuracy] %-18s h=%-4g whole lap: |dp|=%.2e m |dv|=%.2e m/s |dtheta|=%.2e rad |domega|=%.2e rad/s; "
      "|domega| at <0.5 s from an end %.2e, 0.5-1 s %.2e, 1-2 s %.2e, 2-5 s %.2e\n",
      label, h, a.end_position_m, a.end_v_mps, a.end_theta_rad, a.end_omega_radps, a.omega_by_band[0],
      a.omega_by_band[1], a.omega_by_band[2], a.omega_by_band[3]);
}

TEST(TableCsvAccuracy, CircleWithoutDerivatives) {
  const Accuracy a = measure_circle(0.1, false);
  print("spline (no deriv.)", 0.1, a);
  RecordProperty("interior_v_error_mps", std::to_string(a.interior_v_mps));
  RecordProperty("interior_omega_error_radps", std::to_string(a.interior_omega_radps));
  RecordProperty("end_omega_error_radps", std::to_string(a.end_omega_radps));
  // Away from the ends: far below anything a controller would notice (0.1 m/s, 0.1 rad/s nominal).
  EXPECT_LT(a.interior_position_m, 1e-8);
  EXPECT_LT(a.interior_v_mps, 1e-7);
  EXPECT_LT(a.interior_theta_rad, 1e-7);
  EXPECT_LT(a.interior_omega_radps, 1e-5);
  EXPECT_LT(a.omega_by_band[2], 1e-5);  // already 1 s (10 rows) from an end
  // Near the ends the runout end condition keeps the curvature (a natural spline would give
  // omega_r = 0 there, a 100 % error): the end error stays small.
  EXPECT_LT(a.end_v_mps, 1e-5);
  EXPECT_LT(a.end_omega_radps, 1e-4);

  // Coarser tables: the error grows with h (the order shows in the printed numbers).
  const Accuracy a5 = measure_circle(0.5, false);
  const Accuracy a10 = measure_circle(1.0, false);
  print("spline (no deriv.)", 0.5, a5);
  print("spline (no deriv.)", 1.0, a10);
  EXPECT_LT(a.interior_v_mps, a5.interior_v_mps);
  EXPECT_LT(a5.interior_v_mps, a10.interior_v_mps);
  EXPECT_LT(a10.interior_omega_radps, 1e-3);
}

TEST(TableCsvAccuracy, CircleWithDerivatives) {
  const Accuracy a = measure_circle(0.1, true);
  print("quintic Hermite", 0.1, a);
  const Accuracy a10 = measure_circle(1.0, true);
  print("quintic Hermite", 1.0, a10);
  EXPECT_LT(a.end_v_mps, 1e-9);
  EXPECT_LT(a.end_omega_radps, 1e-8);
  EXPECT_LT(a10.end_omega_radps, 1e-4);
}

}  // namespace
}  // namespace ts::formats
