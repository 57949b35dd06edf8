#include "trackstation/core/trajectory.hpp"

#include "trackstation/core/huge_pages.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ts::core {
namespace {

void require_finite(double value, const char* what) {
  if (!std::isfinite(value)) throw std::invalid_argument(std::string(what) + " is not a finite number");
}

/// One piece of a segment path with constant (v, omega) over [t0, t0 + duration].
struct Piece {
  double t0_s;
  double duration_s;
  Pose start;
  double v_mps;
  double omega_radps;
  std::string label;
};

std::string segment_label(std::size_t index, const Segment& s) {
  const char* kind = std::visit(
      [](const auto& seg) -> const char* {
        using T = std::decay_t<decltype(seg)>;
        if constexpr (std::is_same_v<T, Straight>) return "straight";
        if constexpr (std::is_same_v<T, Arc>) return "arc";
        if constexpr (std::is_same_v<T, TurnInPlace>) return "turn";
        return "heading_change";
      },
      s);
  return std::to_string(index) + ":" + kind;
}

/// Sample count for a duration: k = 0..N with N = floor(T / Ts) (tolerating rounding).
std::size_t last_index(double duration_s, double sample_time_s) {
  return static_cast<std::size_t>(std::floor(duration_s / sample_time_s + 1e-9));
}

}  // namespace

Straight Straight::for_distance(double v_mps, double distance_m) {
  require_finite(v_mps, "straight v_mps");
  require_finite(distance_m, "straight distance_m");
  if (v_mps == 0.0) throw std::invalid_argument("straight by distance needs a non-zero v_mps");
  if (distance_m <= 0.0) throw std::invalid_argument("straight distance_m must be > 0");
  return {v_mps, distance_m / std::abs(v_mps)};
}

SegmentPath to_segment_path(const ArcSequence& sequence) {
  require_finite(sequence.v_mps, "arc sequence v_mps");
  SegmentPath path{sequence.start, {}};
  double t_prev = 0.0;
  for (std::size_t i = 0; i < sequence.rows.size(); ++i) {
    const ArcSequenceRow& row = sequence.rows[i];
    require_finite(row.until_s, "arc sequence until_s");
    require_finite(row.omega_radps, "arc sequence omega_radps");
    if (!(row.until_s > t_prev))
      throw std::invalid_argument("arc sequence row " + std::to_string(i) +
                                  ": until_s must be greater than " + std::to_string(t_prev));
    path.segments.emplace_back(Arc{sequence.v_mps, row.omega_radps, row.until_s - t_prev});
    t_prev = row.until_s;
  }
  return path;
}

Trajectory sample_segments(const SegmentPath& path, double sample_time_s) {
  require_finite(sample_time_s, "sample time");
  if (sample_time_s <= 0.0) throw std::invalid_argument("sample time must be > 0");
  require_finite(path.start.x_m, "start x");
  require_finite(path.start.y_m, "start y");
  require_finite(path.start.theta_rad, "start theta");
  if (path.segments.empty()) throw std::invalid_argument("segment path has no segments");

  // Build the constant-(v, omega) pieces; heading changes fold into the next piece's start.
  std::vector<Piece> pieces;
  Trajectory out;
  out.sample_time_s = sample_time_s;
  Pose cursor = path.start;
  double t_s = 0.0;
  double pending_heading_change = 0.0;
  std::string pending_label;
  for (std::size_t i = 0; i < path.segments.size(); ++i) {
    const Segment& seg = path.segments[i];
    double v = 0, w = 0, duration = 0;
    if (const auto* s = std::get_if<Straight>(&seg)) {
      v = s->v_mps, w = 0, duration = s->duration_s;
    } else if (const auto* a = std::get_if<Arc>(&seg)) {
      v = a->v_mps, w = a->omega_radps, duration = a->duration_s;
    } else if (const auto* turn = std::get_if<TurnInPlace>(&seg)) {
      require_finite(turn->angle_rad, "turn angle");
      require_finite(turn->rate_radps, "turn rate");
      if (turn->rate_radps <= 0.0)
        throw std::invalid_argument("segment " + std::to_string(i) + ": turn rate must be > 0");
      if (turn->angle_rad == 0.0)
        throw std::invalid_argument("segment " + std::to_string(i) + ": turn angle must not be 0");
      v = 0, w = std::copysign(turn->rate_radps, turn->angle_rad);
      duration = std::abs(turn->angle_rad) / turn->rate_radps;
    } else {
      const auto& h = std::get<HeadingChange>(seg);
      require_finite(h.delta_rad, "heading change");
      pending_heading_change += h.delta_rad;
      if (pending_label.empty()) pending_label = segment_label(i, seg) + "+";
      continue;
    }
    require_finite(v, "segment v_mps");
    require_finite(w, "segment omega_radps");
    require_finite(duration, "segment duration");
    if (duration <= 0.0)
      throw std::invalid_argument("segment " + std::to_string(i) + ": duration must be > 0");
    cursor.theta_rad += pending_heading_change;
    pending_heading_change = 0.0;
    pieces.push_back({t_s, duration, cursor, v, w, pending_label + segment_label(i, seg)});
    pending_label.clear();
    cursor = integrate_exact(cursor, BodyVelocity{v, w}, duration);
    t_s += duration;
  }
  if (pieces.empty()) throw std::invalid_argument("segment path has no segment that takes time");
  // A trailing heading change applies to the final sample only.
  const double total_s = t_s;

  const std::size_t n = last_index(total_s, sample_time_s);
  reserve_huge(out.samples, n + 1);
  std::size_t piece = 0;
  for (std::size_t k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * sample_time_s;
    // The sample at a boundary already belongs to the next piece (tolerance for rounding of k * Ts).
    while (piece + 1 < pieces.size() && t >= pieces[piece + 1].t0_s - 1e-9 * std::max(1.0, t)) ++piece;
    const Piece& p = pieces[piece];
    const double local = std::clamp(t - p.t0_s, 0.0, p.duration_s);
    Pose pose = integrate_exact(p.start, BodyVelocity{p.v_mps, p.omega_radps}, local);
    if (k == n && pending_heading_change != 0.0 && std::abs(t - total_s) < 1e-9 * std::max(1.0, t))
      pose.theta_rad += pending_heading_change;
    out.samples.push_back({t, pose.x_m, pose.y_m, pose.theta_rad, p.v_mps, p.omega_radps});
  }
  for (const Piece& p : pieces) out.segments.push_back({p.label, p.t0_s, p.t0_s + p.duration_s});
  return out;
}

ReferenceSample feedforward(double t_s, const CurvePoint& p, DrivingDirection direction,
                            double previous_theta_rad) {
  const double speed_sq = p.dx_mps * p.dx_mps + p.dy_mps * p.dy_mps;
  const double speed = std::sqrt(speed_sq);
  const bool reverse = direction == DrivingDirection::kReverse;
  ReferenceSample s{t_s, p.x_m, p.y_m, previous_theta_rad, 0.0, 0.0};
  if (speed < 1e-9) return s;          // standing still: heading held, no rotation
  s.v_mps = reverse ? -speed : speed;  // Eq. 7
  s.omega_radps = (p.dx_mps * p.ddy_mps2 - p.dy_mps * p.ddx_mps2) / speed_sq;         // Eq. 8
  s.theta_rad = std::atan2(p.dy_mps, p.dx_mps) + (reverse ? std::numbers::pi : 0.0);  // Eq. 9, k = 0 or 1
  return s;
}

Trajectory sample_curve(const ParametricCurve& curve, double sample_time_s, DrivingDirection direction,
                        const Placement& placement) {
  require_finite(sample_time_s, "sample time");
  if (sample_time_s <= 0.0) throw std::invalid_argument("sample time must be > 0");
  const double t0 = curve.t_start_s();
  const double t1 = curve.t_end_s();
  require_finite(t0, "curve start time");
  require_finite(t1, "curve end time");
  if (!(t1 > t0)) throw std::invalid_argument("curve must end after it starts");
  const double c = std::cos(placement.frame.theta_rad);
  const double s = std::sin(placement.frame.theta_rad);
  auto place = [&](CurvePoint p) {
    CurvePoint q;
    q.x_m = placement.frame.x_m + c * p.x_m - s * p.y_m;
    q.y_m = placement.frame.y_m + s * p.x_m + c * p.y_m;
    q.dx_mps = c * p.dx_mps - s * p.dy_mps;
    q.dy_mps = s * p.dx_mps + c * p.dy_mps;
    q.ddx_mps2 = c * p.ddx_mps2 - s * p.ddy_mps2;
    q.ddy_mps2 = s * p.ddx_mps2 + c * p.ddy_mps2;
    return q;
  };

  Trajectory out;
  out.sample_time_s = sample_time_s;
  const std::size_t n = last_index(t1 - t0, sample_time_s);
  reserve_huge(out.samples, n + 1);
  double previous_theta =
      placement.frame.theta_rad + (direction == DrivingDirection::kReverse ? std::numbers::pi : 0.0);
  bool first = true;
  for (std::size_t k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * sample_time_s;
    const CurvePoint p = place(curve.evaluate(t0 + t));
    for (double v : {p.x_m, p.y_m, p.dx_mps, p.dy_mps, p.ddx_mps2, p.ddy_mps2})
      if (!std::isfinite(v))
        throw std::invalid_argument("curve is not finite at t = " + std::to_string(t0 + t) + " s");
    ReferenceSample r = feedforward(t, p, direction, previous_theta);
    if (!first) {
      // Unwrap: keep theta_r continuous from sample to sample.
      const double jump = r.theta_rad - previous_theta;
      r.theta_rad -= 2.0 * std::numbers::pi * std::round(jump / (2.0 * std::numbers::pi));
    }
    first = false;
    previous_theta = r.theta_rad;
    out.samples.push_back(r);
  }
  out.segments.push_back({curve.describe(), 0.0, out.samples.back().t_s});
  return out;
}

}  // namespace ts::core
