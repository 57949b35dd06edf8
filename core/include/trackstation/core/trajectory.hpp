#pragma once
// Reference trajectories and their feedforward (paper Section III, Eqs. 7-9).
//
// Every form below is turned into a Trajectory: samples (t, x_r, y_r, theta_r, v_r, omega_r)
// at t_k = k * Ts, k = 0..N, plus the time intervals of its segments (for per-segment metrics).
// Nothing here reads a clock; sample times are arguments.

#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "trackstation/core/kinematics.hpp"

namespace ts::core {

struct ReferenceSample {
  double t_s{0};
  double x_m{0};
  double y_m{0};
  double theta_rad{0};
  double v_mps{0};        // u_r1, Eq. 7
  double omega_radps{0};  // u_r2, Eq. 8
  Pose pose() const { return {x_m, y_m, theta_rad}; }
};

/// A named time interval of the reference (a straight leg, an arc, a row of an arc sequence).
struct SegmentSpan {
  std::string label;
  double t_start_s{0};
  double t_end_s{0};
};

struct Trajectory {
  std::string name;
  double sample_time_s{0.1};
  std::vector<ReferenceSample> samples;
  std::vector<SegmentSpan> segments;
  std::optional<Pose> robot_initial;  // where the robot starts, when the trajectory says so
  double duration_s() const { return samples.empty() ? 0.0 : samples.back().t_s - samples.front().t_s; }
};

// ---------------------------------------------------------------------------------------------
// Segment sequences (and the paper's arc-sequence form, which becomes one).

struct Straight {
  double v_mps{0};  // negative drives backwards (heading unchanged)
  double duration_s{0};
  /// A straight covering distance_m (> 0) at speed v_mps (!= 0).
  static Straight for_distance(double v_mps, double distance_m);
};
struct Arc {
  double v_mps{0};
  double omega_radps{0};
  double duration_s{0};
};
struct TurnInPlace {
  double angle_rad{0};   // signed: positive turns counter-clockwise
  double rate_radps{0};  // magnitude of the turn rate (> 0)
};
/// An instantaneous change of the reference heading (the paper's square corners): it takes no
/// time, leaves v_r and omega_r as they are, and the sample at its time already carries it.
struct HeadingChange {
  double delta_rad{0};
};
using Segment = std::variant<Straight, Arc, TurnInPlace, HeadingChange>;

struct SegmentPath {
  Pose start;
  std::vector<Segment> segments;
};

/// The paper's Section VI form: constant v, omega piecewise constant, rows of (until time, omega).
struct ArcSequenceRow {
  double until_s{0};
  double omega_radps{0};
};
struct ArcSequence {
  Pose start;
  double v_mps{0};
  std::vector<ArcSequenceRow> rows;  // until_s strictly increasing, first > 0
};

/// Converts an arc sequence into the equivalent segment path (one Arc per row).
SegmentPath to_segment_path(const ArcSequence& sequence);

/// Samples a segment path at Ts. Throws std::invalid_argument for a non-positive Ts, a segment
/// with a non-positive duration, or a non-finite number.
Trajectory sample_segments(const SegmentPath& path, double sample_time_s);

// ---------------------------------------------------------------------------------------------
// Parametric curves x(t), y(t) with first and second derivatives.

struct CurvePoint {
  double x_m{0}, y_m{0};
  double dx_mps{0}, dy_mps{0};
  double ddx_mps2{0}, ddy_mps2{0};
};

class ParametricCurve {
 public:
  virtual ~ParametricCurve() = default;
  virtual CurvePoint evaluate(double t_s) const = 0;
  virtual double t_start_s() const = 0;
  virtual double t_end_s() const = 0;
  virtual std::string describe() const = 0;
};

/// x = cx + r cos(phase + rate t), y = cy + r sin(phase + rate t); analytic derivatives.
class CircleCurve final : public ParametricCurve {
 public:
  CircleCurve(double cx_m, double cy_m, double radius_m, double rate_radps, double phase_rad,
              double duration_s);
  CurvePoint evaluate(double t_s) const override;
  double t_start_s() const override { return 0.0; }
  double t_end_s() const override { return duration_s_; }
  std::string describe() const override;

 private:
  double cx_, cy_, r_, rate_, phase_, duration_s_;
};

/// Lissajous figure-eight: x = cx + ax sin(fx t), y = cy + ay sin(fy t); analytic derivatives.
class LissajousCurve final : public ParametricCurve {
 public:
  LissajousCurve(double cx_m, double cy_m, double ax_m, double ay_m, double fx_radps, double fy_radps,
                 double duration_s);
  CurvePoint evaluate(double t_s) const override;
  double t_start_s() const override { return 0.0; }
  double t_end_s() const override { return duration_s_; }
  std::string describe() const override;

 private:
  double cx_, cy_, ax_, ay_, fx_, fy_, duration_s_;
};

/// x(t), y(t) typed as expressions of t (muparser syntax), differentiated numerically with
/// five-point central differences (see docs/file-formats.md for the step and its accuracy).
/// The constructor throws std::invalid_argument naming the expression and the position of a
/// syntax error, or an expression that does not evaluate to a finite number at t_start.
class ExpressionCurve final : public ParametricCurve {
 public:
  ExpressionCurve(std::string x_expression, std::string y_expression, double t_start_s, double t_end_s);
  ~ExpressionCurve() override;
  CurvePoint evaluate(double t_s) const override;
  double t_start_s() const override { return t0_; }
  double t_end_s() const override { return t1_; }
  std::string describe() const override;
  static constexpr double kDerivativeStep_s = 1e-3;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double t0_, t1_;
};

/// A sampled table (t, x, y) with optional derivatives. Without derivatives: a cubic spline
/// through the points (C2, parabolic-runout ends), differentiated analytically. With (dx, dy) and (ddx, ddy):
/// quintic Hermite interpolation that matches all three at every row.
struct TableRow {
  double t_s{0}, x_m{0}, y_m{0};
  double dx_mps{0}, dy_mps{0}, ddx_mps2{0}, ddy_mps2{0};
};
class TableCurve final : public ParametricCurve {
 public:
  /// rows: at least 3, t strictly increasing, all finite. has_derivatives: dx..ddy are given.
  TableCurve(std::vector<TableRow> rows, bool has_derivatives);
  CurvePoint evaluate(double t_s) const override;
  double t_start_s() const override { return rows_.front().t_s; }
  double t_end_s() const override { return rows_.back().t_s; }
  std::string describe() const override;
  bool has_derivatives() const { return has_derivatives_; }

 private:
  std::vector<TableRow> rows_;
  bool has_derivatives_;
  std::vector<double> mx_, my_;  // spline second derivatives at the knots (no-derivative case)
};

enum class DrivingDirection { kForward, kReverse };

/// Where a parametric curve's frame sits in the world: its points are rotated by theta and
/// shifted by (x, y). Identity by default.
struct Placement {
  Pose frame;
};

/// Eqs. 7-9 at one point: v_r = +-sqrt(x'^2 + y'^2), omega_r = (x' y'' - y' x'') / (x'^2 + y'^2),
/// theta_r = atan2(y', x') + k pi. Where the speed is below 1e-9 m/s the heading is held
/// (previous_theta_rad) and omega_r is 0.
ReferenceSample feedforward(double t_s, const CurvePoint& p, DrivingDirection direction,
                            double previous_theta_rad);

/// Samples a parametric curve at Ts from its t_start, with Eqs. 7-9. theta_r is unwrapped
/// (continuous), sample times start at 0.
Trajectory sample_curve(const ParametricCurve& curve, double sample_time_s, DrivingDirection direction,
                        const Placement& placement = {});

}  // namespace ts::core
