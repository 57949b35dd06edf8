#pragma once
// A pose advanced by many short exact arcs (Eq. 6 with (v, omega) held, integrate_exact's arc), for the
// wheel-level plants' 1 kHz ground truth and odometry. integrate_exact computes sin and cos of the
// heading at every arc; ArcPose carries the heading's cosine and sine from arc to arc instead, rotating
// them by the arc's small angle (whose sine and cosine come from their Taylor series), and recomputes
// them with std::cos and std::sin every kResyncArcs arcs, so the carried values never drift further than
// a few tens of ulp from those of the heading itself. x, y and theta are summed exactly as
// integrate_exact sums them; the increments agree with its to about 1e-14 relative (tests/core/
// arc_pose_test.cpp). Arcs with |omega dt| >= kMaxCarriedTurnRad take integrate_exact's own path.
//
// ArcPosePair advances two poses (the wheel-level plants' truth and odometry) by arcs from wheel
// travel in the two lanes of one vector (GCC's vector extension: SSE2 on x86-64, scalar code where
// there is no vector unit), bit for bit as advance() on each.
//
// Plain value type, no thread of its own; metres, radians.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "trackstation/core/kinematics.hpp"

namespace ts::core {

class ArcPose {
 public:
  /// Arcs between two recomputations of the carried cosine and sine.
  static constexpr int kResyncArcs = 32;
  /// Largest |turn| of one arc [rad] the carried path takes (the series below are exact to well under an
  /// ulp there); larger turns take integrate_exact's path.
  static constexpr double kMaxCarriedTurnRad = 0.05;

  ArcPose() = default;
  explicit ArcPose(const Pose& pose) { reset(pose); }

  void reset(const Pose& pose) {
    pose_ = pose;
    since_sync_ = kResyncArcs;  // the next arc recomputes
  }

  /// Advances along the arc of length ds_m [m] that turns by dtheta_rad [rad]: integrate_exact(pose,
  /// {ds_m, dtheta_rad}, 1).
  void advance(double ds_m, double dtheta_rad) {
    if (!(std::abs(dtheta_rad) < kMaxCarriedTurnRad)) {  // large, inf or NaN: the reference path
      pose_ = integrate_exact(pose_, BodyVelocity{ds_m, dtheta_rad}, 1.0);
      since_sync_ = kResyncArcs;
      return;
    }
    if (since_sync_ >= kResyncArcs) {
      cos_ = std::cos(pose_.theta_rad);
      sin_ = std::sin(pose_.theta_rad);
      since_sync_ = 0;
    }
    ++since_sync_;
    carried_arc(pose_.x_m, pose_.y_m, pose_.theta_rad, cos_, sin_, ds_m, dtheta_rad);
  }

  const Pose& pose() const { return pose_; }

 private:
  friend class ArcPosePair;
  /// The carried path of one arc (ds_m, dtheta_rad) on x, y, theta and the carried cosine and sine of
  /// theta: for Real a double (advance()) or a vector of them (ArcPosePair's lanes), the same operations
  /// in the same order.
  template <typename Real>
  static void carried_arc(Real& x_m, Real& y_m, Real& theta_rad, Real& cos_theta, Real& sin_theta, Real ds_m,
                          Real dtheta_rad) {
    // sin(h)/h and cos(h) of the half turn, |h| < 0.025: their series to h^6 (the next terms are below
    // 4e-18).
    const Real half = dtheta_rad / 2.0;
    const Real z = half * half;
    const Real sinc = 1.0 + z * (kS1 + z * (kS2 + z * kS3));
    const Real cos_h = 1.0 + z * (kC1 + z * (kC2 + z * kC3));
    const Real sin_h = half * sinc;
    // The midpoint heading theta + h, then theta + 2h = theta + dtheta.
    const Real cos_mid = cos_theta * cos_h - sin_theta * sin_h;
    const Real sin_mid = sin_theta * cos_h + cos_theta * sin_h;
    cos_theta = cos_mid * cos_h - sin_mid * sin_h;
    sin_theta = sin_mid * cos_h + cos_mid * sin_h;
    const Real chord = ds_m * sinc;
    x_m = x_m + chord * cos_mid;
    y_m = y_m + chord * sin_mid;
    theta_rad = theta_rad + dtheta_rad;
  }

  static constexpr double kS1 = -1.0 / 6.0, kS2 = 1.0 / 120.0, kS3 = -1.0 / 5040.0;
  static constexpr double kC1 = -1.0 / 2.0, kC2 = 1.0 / 24.0, kC3 = -1.0 / 720.0;
  Pose pose_{};
  double cos_{1.0}, sin_{0.0};  // of pose_.theta_rad (up to the carried rounding)
  int since_sync_{kResyncArcs};
};

/// Two ArcPoses advanced side by side by arcs from wheel travel: advance(left, right) is
/// a.advance((left[0] + right[0]) / 2, (right[0] - left[0]) / base_a_m) and the same for b in lane 1,
/// bit for bit. The carried path is ArcPose::carried_arc on the two lanes of a vector; a recomputation or a
/// large turn goes to each pose's own advance(). The pair holds the poses' state from its construction to
/// store(); the poses are not to be used in between.
class ArcPosePair {
 public:
  using Pair = double __attribute__((vector_size(2 * sizeof(double))));  ///< lane 0: a, lane 1: b

  ArcPosePair(ArcPose& a, ArcPose& b, double base_a_m, double base_b_m)
      : a_(a), b_(b), base_m_{base_a_m, base_b_m} {
    load();
  }

  /// One arc of each pose from each wheel's travel [m].
  void advance(Pair left_m, Pair right_m) {
    const Pair ds = (left_m + right_m) / 2.0;
    const Pair dtheta = (right_m - left_m) / base_m_;
    const bool small = (std::abs(dtheta[0]) < ArcPose::kMaxCarriedTurnRad) &
                       (std::abs(dtheta[1]) < ArcPose::kMaxCarriedTurnRad);
    if (!small || carried_ >= carried_limit_) {
      advance_each(ds, dtheta);
      return;
    }
    ++carried_;
    ArcPose::carried_arc(x_, y_, theta_, cos_, sin_, ds, dtheta);
  }

  /// Writes the state back into the two poses.
  void store() {
    a_.pose_ = {x_[0], y_[0], theta_[0]};
    b_.pose_ = {x_[1], y_[1], theta_[1]};
    a_.cos_ = cos_[0];
    b_.cos_ = cos_[1];
    a_.sin_ = sin_[0];
    b_.sin_ = sin_[1];
    a_.since_sync_ += carried_;
    b_.since_sync_ += carried_;
    carried_limit_ -= carried_;
    carried_ = 0;
  }

 private:
  void load() {
    x_ = Pair{a_.pose_.x_m, b_.pose_.x_m};
    y_ = Pair{a_.pose_.y_m, b_.pose_.y_m};
    theta_ = Pair{a_.pose_.theta_rad, b_.pose_.theta_rad};
    cos_ = Pair{a_.cos_, b_.cos_};
    sin_ = Pair{a_.sin_, b_.sin_};
    carried_ = 0;
    carried_limit_ = ArcPose::kResyncArcs - std::max(a_.since_sync_, b_.since_sync_);
  }
  /// A recomputation (every kResyncArcs arcs) or a large turn: each pose its own advance(), out of line.
  [[gnu::noinline]] void advance_each(Pair ds, Pair dtheta) {
    store();
    a_.advance(ds[0], dtheta[0]);
    b_.advance(ds[1], dtheta[1]);
    load();
  }

  ArcPose& a_;
  ArcPose& b_;
  Pair base_m_;
  Pair x_{}, y_{}, theta_{}, cos_{}, sin_{};
  int carried_{0};        // carried arcs since load() or store()
  int carried_limit_{0};  // carried arcs before either pose recomputes
};

/// Dead reckoning from encoder count increments on an ArcPose: Odometry's arcs (the same distances,
/// the same (ds, dtheta) per update) for the plants' inner loop.
class ArcOdometry {
 public:
  ArcOdometry(DriveGeometry geometry, double counts_per_wheel_rev)
      : wheel_base_m_(geometry.wheel_base_m),
        metres_per_count_(2.0 * std::numbers::pi * geometry.wheel_radius_m / counts_per_wheel_rev) {}

  void reset(const Pose& pose) { arc_.reset(pose); }

  /// Advances by the count increments of each wheel since the last update (Eqs. 3-4 on distances,
  /// then an exact arc).
  void update(double left_counts_delta, double right_counts_delta) {
    const double dl = left_counts_delta * metres_per_count_;
    const double dr = right_counts_delta * metres_per_count_;
    arc_.advance((dl + dr) / 2.0, (dr - dl) / wheel_base_m_);
  }

  const Pose& pose() const { return arc_.pose(); }
  double metres_per_count() const { return metres_per_count_; }
  double wheel_base_m() const { return wheel_base_m_; }
  /// The pose that update() advances (for an ArcPosePair).
  ArcPose& arc_pose() { return arc_; }

 private:
  double wheel_base_m_;
  double metres_per_count_;
  ArcPose arc_;
};

}  // namespace ts::core
