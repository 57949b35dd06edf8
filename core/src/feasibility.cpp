#include "trackstation/core/feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace ts::core {

const char* to_string(LimitKind kind) {
  switch (kind) {
    case LimitKind::kLeftWheelSpeed:
      return "left wheel speed";
    case LimitKind::kRightWheelSpeed:
      return "right wheel speed";
    case LimitKind::kLeftWheelAccel:
      return "left wheel acceleration";
    case LimitKind::kRightWheelAccel:
      return "right wheel acceleration";
  }
  return "?";
}

namespace {
/// Collects runs of consecutive over-limit values into intervals.
class IntervalCollector {
 public:
  IntervalCollector(LimitKind kind, double limit) : kind_(kind), limit_(limit) {}
  void add(double t_start_s, double t_end_s, double value, std::vector<Violation>& out) {
    const double a = std::abs(value);
    if (a > limit_ * (1.0 + 1e-12)) {
      if (!open_) open_ = Violation{kind_, t_start_s, t_end_s, a, limit_};
      open_->t_end_s = t_end_s;
      open_->peak = std::max(open_->peak, a);
    } else {
      flush(out);
    }
  }
  void flush(std::vector<Violation>& out) {
    if (open_) out.push_back(*open_);
    open_.reset();
  }

 private:
  LimitKind kind_;
  double limit_;
  std::optional<Violation> open_;
};
}  // namespace

FeasibilityReport check_feasibility(const Trajectory& trajectory, const DriveGeometry& geometry,
                                    const RobotLimits& limits) {
  FeasibilityReport report;
  const auto& s = trajectory.samples;
  report.summary.duration_s = trajectory.duration_s();
  IntervalCollector ls(LimitKind::kLeftWheelSpeed, limits.max_wheel_speed_mps);
  IntervalCollector rs(LimitKind::kRightWheelSpeed, limits.max_wheel_speed_mps);
  IntervalCollector la(LimitKind::kLeftWheelAccel, limits.max_wheel_accel_mps2);
  IntervalCollector ra(LimitKind::kRightWheelAccel, limits.max_wheel_accel_mps2);
  std::vector<Violation> speed, accel;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const WheelSpeeds w =
        wheel_speeds_from_body(BodyVelocity{s[k].v_mps, s[k].omega_radps}, geometry.wheel_base_m);
    report.summary.max_abs_v_mps = std::max(report.summary.max_abs_v_mps, std::abs(s[k].v_mps));
    report.summary.max_abs_omega_radps =
        std::max(report.summary.max_abs_omega_radps, std::abs(s[k].omega_radps));
    report.summary.max_abs_wheel_speed_mps =
        std::max({report.summary.max_abs_wheel_speed_mps, std::abs(w.left_mps), std::abs(w.right_mps)});
    ls.add(s[k].t_s, s[k].t_s, w.left_mps, speed);
    rs.add(s[k].t_s, s[k].t_s, w.right_mps, speed);
    if (k + 1 < s.size()) {
      const double dt = s[k + 1].t_s - s[k].t_s;
      report.summary.path_length_m += std::hypot(s[k + 1].x_m - s[k].x_m, s[k + 1].y_m - s[k].y_m);
      const WheelSpeeds w1 =
          wheel_speeds_from_body(BodyVelocity{s[k + 1].v_mps, s[k + 1].omega_radps}, geometry.wheel_base_m);
      const double al = (w1.left_mps - w.left_mps) / dt, ar = (w1.right_mps - w.right_mps) / dt;
      report.summary.max_abs_wheel_accel_mps2 =
          std::max({report.summary.max_abs_wheel_accel_mps2, std::abs(al), std::abs(ar)});
      la.add(s[k].t_s, s[k + 1].t_s, al, accel);
      ra.add(s[k].t_s, s[k + 1].t_s, ar, accel);
      // A heading change that the feedforward does not explain (omega_r * dt) is a jump.
      const double explained = 0.5 * (s[k].omega_radps + s[k + 1].omega_radps) * dt;
      const double dtheta = s[k + 1].theta_rad - s[k].theta_rad - explained;
      if (std::abs(dtheta) > 0.1) report.heading_jumps.push_back({s[k + 1].t_s, dtheta});
    }
  }
  for (auto* c : {&ls, &rs}) c->flush(speed);
  for (auto* c : {&la, &ra}) c->flush(accel);
  report.violations = speed;
  report.violations.insert(report.violations.end(), accel.begin(), accel.end());
  std::stable_sort(report.violations.begin(), report.violations.end(),
                   [](const Violation& a, const Violation& b) { return a.t_start_s < b.t_start_s; });
  return report;
}

}  // namespace ts::core
