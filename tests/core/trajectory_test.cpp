#include "trackstation/core/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "trackstation/fixtures/paper_paths.hpp"

namespace ts::core {
namespace {
using testing::kPi;

TEST(PaperSquare, SamplesHeadingJumpsAndCorners) {
  const Trajectory t = testing::paper_square();
  ASSERT_EQ(t.samples.size(), 801u);  // 0 .. 80 s at 0.1 s
  const ReferenceSample& before = t.samples[199];
  const ReferenceSample& at20 = t.samples[200];
  EXPECT_NEAR(before.t_s, 19.9, 1e-12);
  EXPECT_NEAR(before.theta_rad, 0.0, 1e-12);
  EXPECT_NEAR(before.x_m, 1.99, 1e-12);
  // The sample at 20 s already carries the new heading, and sits at the corner.
  EXPECT_NEAR(at20.theta_rad, kPi / 2, 1e-12);
  EXPECT_NEAR(at20.x_m, 2.0, 1e-12);
  EXPECT_NEAR(at20.y_m, 0.0, 1e-12);
  EXPECT_NEAR(t.samples[400].theta_rad, kPi, 1e-12);
  EXPECT_NEAR(t.samples[600].theta_rad, 3 * kPi / 2, 1e-12);
  EXPECT_NEAR(t.samples[400].x_m, 2.0, 1e-12);
  EXPECT_NEAR(t.samples[400].y_m, 2.0, 1e-12);
  EXPECT_NEAR(t.samples.back().x_m, 0.0, 1e-12);
  EXPECT_NEAR(t.samples.back().y_m, 0.0, 1e-12);
  for (const ReferenceSample& s : t.samples) {
    EXPECT_DOUBLE_EQ(s.v_mps, 0.1);
    EXPECT_DOUBLE_EQ(s.omega_radps, 0.0);  // corners are jumps of theta_r only
  }
  ASSERT_EQ(t.segments.size(), 4u);
  EXPECT_DOUBLE_EQ(t.segments[1].t_start_s, 20.0);
  EXPECT_DOUBLE_EQ(t.segments[3].t_end_s, 80.0);
}

TEST(PaperArcs, RowsBecomeArcs) {
  const Trajectory t = testing::paper_arcs();
  ASSERT_EQ(t.samples.size(), 473u);  // 0 .. 47.2 s
  EXPECT_NEAR(t.samples.back().t_s, 47.2, 1e-9);
  EXPECT_DOUBLE_EQ(t.samples[0].theta_rad, -0.2);
  EXPECT_DOUBLE_EQ(t.samples[149].omega_radps, 0.025);
  EXPECT_DOUBLE_EQ(t.samples[150].omega_radps, 0.30);  // the row boundary belongs to the next row
  EXPECT_DOUBLE_EQ(t.samples[269].omega_radps, 0.30);
  EXPECT_DOUBLE_EQ(t.samples[270].omega_radps, -0.14);
  EXPECT_DOUBLE_EQ(t.samples[360].omega_radps, 0.287);
  // Heading integrates omega: -0.2 + 0.025*15 + 0.3*12 + (-0.14)*9 + 0.287*11.2
  EXPECT_NEAR(t.samples.back().theta_rad, -0.2 + 0.375 + 3.6 - 1.26 + 0.287 * 11.2, 1e-9);
  ASSERT_EQ(t.segments.size(), 4u);
  // Positions follow the arcs: compare with a fine Euler integration of the same v, omega.
  Pose p{0, 0, -0.2};
  const int sub = 1000;
  for (std::size_t k = 0; k + 1 < t.samples.size(); ++k) {
    for (int i = 0; i < sub; ++i)
      p = integrate_euler(p, BodyVelocity{t.samples[k].v_mps, t.samples[k].omega_radps}, 0.1 / sub);
  }
  EXPECT_NEAR(p.x_m, t.samples.back().x_m, 1e-3);
  EXPECT_NEAR(p.y_m, t.samples.back().y_m, 1e-3);
}

TEST(Segments, StraightByDistanceTurnInPlaceAndArc) {
  SegmentPath path{{0, 0, 0},
                   {Straight::for_distance(0.5, 1.0), TurnInPlace{kPi / 2, 0.5}, Arc{0.2, -0.1, 3.0}}};
  const Trajectory t = sample_segments(path, 0.1);
  // 2 s straight + pi s turn + 3 s arc = 8.14 s -> samples 0..81
  ASSERT_EQ(t.samples.size(), 82u);
  EXPECT_NEAR(t.samples[20].x_m, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.samples[20].v_mps, 0.0);
  EXPECT_DOUBLE_EQ(t.samples[20].omega_radps, 0.5);
  EXPECT_NEAR(t.samples[30].theta_rad, 0.5, 1e-12);
  EXPECT_NEAR(t.samples[30].x_m, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.samples.back().v_mps, 0.2);
  EXPECT_DOUBLE_EQ(t.samples.back().omega_radps, -0.1);
}

TEST(Segments, NegativeTurnAngleTurnsClockwise) {
  const Trajectory t = sample_segments(SegmentPath{{0, 0, 0}, {TurnInPlace{-kPi, 1.0}}}, 0.1);
  EXPECT_DOUBLE_EQ(t.samples[1].omega_radps, -1.0);
  EXPECT_NEAR(t.samples[31].theta_rad, -3.1, 1e-12);
}

TEST(Segments, ReverseStraightKeepsHeadingAndMovesBack) {
  const Trajectory t = sample_segments(SegmentPath{{0, 0, 0}, {Straight{-0.1, 10}}}, 0.1);
  EXPECT_NEAR(t.samples.back().x_m, -1.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.samples.back().theta_rad, 0.0);
  EXPECT_DOUBLE_EQ(t.samples.back().v_mps, -0.1);
}

TEST(Segments, InvalidInputThrows) {
  EXPECT_THROW(sample_segments(SegmentPath{{0, 0, 0}, {Straight{0.1, -1}}}, 0.1), std::invalid_argument);
  EXPECT_THROW(sample_segments(SegmentPath{{0, 0, 0}, {Straight{0.1, 0}}}, 0.1), std::invalid_argument);
  EXPECT_THROW(sample_segments(SegmentPath{{0, 0, 0}, {Straight{NAN, 1}}}, 0.1), std::invalid_argument);
  EXPECT_THROW(sample_segments(SegmentPath{{0, 0, 0}, {}}, 0.1), std::invalid_argument);
  EXPECT_THROW(sample_segments(SegmentPath{{0, 0, 0}, {HeadingChange{1.0}}}, 0.1), std::invalid_argument);
  EXPECT_THROW(sample_segments(SegmentPath{{0, 0, 0}, {Straight{0.1, 1}}}, 0.0), std::invalid_argument);
  EXPECT_THROW(sample_segments(SegmentPath{{0, 0, 0}, {TurnInPlace{1.0, 0.0}}}, 0.1), std::invalid_argument);
  EXPECT_THROW(Straight::for_distance(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(to_segment_path(ArcSequence{{0, 0, 0}, 0.2, {{15, 0.1}, {10, 0.2}}}), std::invalid_argument);
}

// --- Feedforward (Eqs. 7-9) against analytic derivatives ------------------------------------

TEST(Feedforward, CircleGivesConstantSpeedAndRate) {
  const CircleCurve circle(1.0, 2.0, 0.5, 0.4, 0.0, 20.0);
  const Trajectory t = sample_curve(circle, 0.1, DrivingDirection::kForward);
  ASSERT_EQ(t.samples.size(), 201u);
  for (const ReferenceSample& s : t.samples) {
    EXPECT_NEAR(s.v_mps, 0.2, 1e-12);
    EXPECT_NEAR(s.omega_radps, 0.4, 1e-12);
    EXPECT_NEAR(s.theta_rad, kPi / 2 + 0.4 * s.t_s, 1e-9);  // tangent, unwrapped
  }
  EXPECT_NEAR(t.samples[0].x_m, 1.5, 1e-12);
}

TEST(Feedforward, ReverseDrivingFlipsSpeedSignAndAddsPi) {
  const CircleCurve circle(0.0, 0.0, 1.0, 0.2, 0.0, 10.0);
  const Trajectory f = sample_curve(circle, 0.1, DrivingDirection::kForward);
  const Trajectory r = sample_curve(circle, 0.1, DrivingDirection::kReverse);
  for (std::size_t k = 0; k < f.samples.size(); ++k) {
    EXPECT_NEAR(r.samples[k].v_mps, -f.samples[k].v_mps, 1e-12);
    EXPECT_NEAR(r.samples[k].omega_radps, f.samples[k].omega_radps, 1e-12);
    EXPECT_NEAR(std::remainder(r.samples[k].theta_rad - f.samples[k].theta_rad - kPi, 2 * kPi), 0.0, 1e-9);
  }
}

TEST(Feedforward, LissajousMatchesAnalyticFormulas) {
  const double ax = 1.0, ay = 0.5, fx = 0.1, fy = 0.2;
  const LissajousCurve eight(0, 0, ax, ay, fx, fy, 2 * kPi / fx);
  const Trajectory t = sample_curve(eight, 0.1, DrivingDirection::kForward);
  for (const ReferenceSample& s : t.samples) {
    const double dx = ax * fx * std::cos(fx * s.t_s), dy = ay * fy * std::cos(fy * s.t_s);
    const double ddx = -ax * fx * fx * std::sin(fx * s.t_s), ddy = -ay * fy * fy * std::sin(fy * s.t_s);
    EXPECT_NEAR(s.v_mps, std::hypot(dx, dy), 1e-12);
    EXPECT_NEAR(s.omega_radps, (dx * ddy - dy * ddx) / (dx * dx + dy * dy), 1e-12);
    EXPECT_NEAR(std::remainder(s.theta_rad - std::atan2(dy, dx), 2 * kPi), 0.0, 1e-9);
  }
}

TEST(Feedforward, StandingStillHoldsHeading) {
  const ReferenceSample s =
      feedforward(1.0, CurvePoint{1, 1, 0, 0, 0.3, 0.1}, DrivingDirection::kForward, 0.7);
  EXPECT_DOUBLE_EQ(s.theta_rad, 0.7);
  EXPECT_DOUBLE_EQ(s.v_mps, 0.0);
  EXPECT_DOUBLE_EQ(s.omega_radps, 0.0);
}

TEST(Feedforward, PlacementRotatesAndShiftsTheCurve) {
  const CircleCurve circle(0.0, 0.0, 1.0, 0.5, 0.0, 4.0);
  const Trajectory t = sample_curve(circle, 0.1, DrivingDirection::kForward, Placement{{2.0, 3.0, kPi / 2}});
  EXPECT_NEAR(t.samples[0].x_m, 2.0, 1e-12);
  EXPECT_NEAR(t.samples[0].y_m, 4.0, 1e-12);
  EXPECT_NEAR(std::remainder(t.samples[0].theta_rad - kPi, 2 * kPi), 0.0, 1e-12);
  EXPECT_NEAR(t.samples[0].omega_radps, 0.5, 1e-12);
}

TEST(ExpressionCurve, MatchesTheAnalyticCircle) {
  const ExpressionCurve expr("0.5*cos(0.4*t)", "0.5*sin(0.4*t)", 0.0, 20.0);
  const CircleCurve circle(0.0, 0.0, 0.5, 0.4, 0.0, 20.0);
  for (double t = 0; t <= 20.0; t += 0.37) {
    const CurvePoint a = expr.evaluate(t), b = circle.evaluate(t);
    EXPECT_NEAR(a.x_m, b.x_m, 1e-15);
    EXPECT_NEAR(a.dx_mps, b.dx_mps, 1e-10);
    EXPECT_NEAR(a.dy_mps, b.dy_mps, 1e-10);
    EXPECT_NEAR(a.ddx_mps2, b.ddx_mps2, 1e-8);
    EXPECT_NEAR(a.ddy_mps2, b.ddy_mps2, 1e-8);
  }
}

TEST(ExpressionCurve, SyntaxErrorsNameTheExpressionAndPosition) {
  try {
    ExpressionCurve bad("cos(t", "t", 0.0, 1.0);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("x expression 'cos(t'"), std::string::npos) << what;
    EXPECT_NE(what.find("at character"), std::string::npos) << what;
  }
  EXPECT_THROW(ExpressionCurve("t", "q*t", 0.0, 1.0), std::invalid_argument);  // unknown variable
  EXPECT_THROW(ExpressionCurve("t", "t", 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(ExpressionCurve("1/t", "t", 0.0, 1.0), std::invalid_argument);  // not finite at t_start
}

TEST(TableCurve, SplineWithoutDerivativesApproximatesACircle) {
  // A circle sampled every 0.1 s (r = 1 m, 0.2 rad/s): spline derivatives away from the ends.
  std::vector<TableRow> rows;
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.1 * k;
    rows.push_back({t, std::cos(0.2 * t), std::sin(0.2 * t)});
  }
  const TableCurve table(rows, false);
  const Trajectory tr = sample_curve(table, 0.1, DrivingDirection::kForward);
  double max_v_err = 0, max_w_err = 0;
  for (const ReferenceSample& s : tr.samples) {
    if (s.t_s < 2.0 || s.t_s > 28.0) continue;
    max_v_err = std::max(max_v_err, std::abs(s.v_mps - 0.2));
    max_w_err = std::max(max_w_err, std::abs(s.omega_radps - 0.2));
  }
  EXPECT_LT(max_v_err, 1e-6);
  EXPECT_LT(max_w_err, 1e-4);
  // The ends keep the curvature (a natural spline would give omega_r = 0 there).
  EXPECT_NEAR(tr.samples.front().omega_radps, 0.2, 1e-3);
  EXPECT_NEAR(tr.samples.back().omega_radps, 0.2, 1e-3);
  // Between knots too.
  const CurvePoint mid = table.evaluate(10.05);
  EXPECT_NEAR(mid.x_m, std::cos(0.2 * 10.05), 1e-7);
}

TEST(TableCurve, QuinticHermiteReproducesGivenDerivatives) {
  std::vector<TableRow> rows;
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.5 * k;
    rows.push_back({t, t * t * t, 2 * t, 3 * t * t, 2.0, 6 * t, 0.0});
  }
  const TableCurve table(rows, true);
  for (double t = 0.0; t <= 10.0; t += 0.13) {  // a cubic is reproduced exactly by a quintic
    const CurvePoint p = table.evaluate(t);
    EXPECT_NEAR(p.x_m, t * t * t, 1e-9);
    EXPECT_NEAR(p.dx_mps, 3 * t * t, 1e-9);
    EXPECT_NEAR(p.ddx_mps2, 6 * t, 1e-8);
    EXPECT_NEAR(p.y_m, 2 * t, 1e-12);
    EXPECT_NEAR(p.dy_mps, 2.0, 1e-12);
  }
}

TEST(TableCurve, RejectsBadTables) {
  EXPECT_THROW(TableCurve({{0, 0, 0}, {1, 1, 1}}, false), std::invalid_argument);
  EXPECT_THROW(TableCurve({{0, 0, 0}, {1, 1, 1}, {1, 2, 2}}, false), std::invalid_argument);
  EXPECT_THROW(TableCurve({{0, 0, 0}, {1, NAN, 1}, {2, 2, 2}}, false), std::invalid_argument);
}

}  // namespace
}  // namespace ts::core
