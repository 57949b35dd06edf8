#pragma once
// The paper's feedforward kinematic tracking controller (Section IV, Eqs. 10-13, 17, 21-22),
// behind an interface that further control laws implement.
//
// Thread: a controller is used by one thread at a time (the runner's, or the firmware's
// control task). step() does not allocate.

#include <string_view>
#include <type_traits>
#include <variant>

#include "trackstation/core/angles.hpp"
#include "trackstation/core/kinematics.hpp"
#include "trackstation/core/trajectory.hpp"

namespace ts::core {

/// Tracking error in the robot frame, Eq. 11; e3 wrapped to (-pi, pi].
template <typename Real>
struct TrackingErrorT {
  Real e1_m{0};
  Real e2_m{0};
  Real e3_rad{0};
};
using TrackingError = TrackingErrorT<double>;

/// Eq. 11: rotate the world-frame error (Eq. 10) into the robot frame.
template <typename Real>
TrackingErrorT<Real> tracking_error(PoseT<Real> reference, PoseT<Real> robot) {
  using std::cos;
  using std::sin;
  const Real dx = reference.x_m - robot.x_m;
  const Real dy = reference.y_m - robot.y_m;
  const Real e3 = wrap_to_pi(reference.theta_rad - robot.theta_rad);
  if constexpr (std::is_same_v<Real, double>) {
    const SinCosT<double> h = sincos_d(robot.theta_rad);  // inline, one reduction (sincos.hpp)
    return {h.cos * dx + h.sin * dy, -h.sin * dx + h.cos * dy, e3};
  } else {
    const Real c = cos(robot.theta_rad);
    const Real s = sin(robot.theta_rad);
    return {c * dx + s * dy, -s * dx + c * dy, e3};
  }
}

template <typename Real>
struct GainsT {
  Real k1{0};
  Real k2{0};
  Real k3{0};
};
using Gains = GainsT<double>;

/// Fixed gains. Table 1: k1 = 0.8, k2 = 3.0, k3 = 0.8 (from zeta = 0.2, a fixed wn = 2, g = 30,
/// |v_r| = 0.1 m/s).
struct FixedGains {
  double k1{0.8};
  double k2{3.0};
  double k3{0.8};
};
/// Scheduled gains, Eqs. 21-22 evaluated at every sample: wn = sqrt(omega_r^2 + g v_r^2),
/// k1 = k3 = 2 zeta wn, k2 = g |v_r|. Table 1: zeta = 0.2, g = 30.
struct ScheduledGains {
  double zeta{0.2};
  double g{30.0};
};
using GainMode = std::variant<FixedGains, ScheduledGains>;

/// Eq. 22.
template <typename Real>
Real natural_frequency(Real v_r_mps, Real omega_r_radps, Real g) {
  using std::sqrt;
  return sqrt(omega_r_radps * omega_r_radps + g * v_r_mps * v_r_mps);
}

/// Eq. 21 at one sample.
template <typename Real>
GainsT<Real> scheduled_gains(Real zeta, Real g, Real v_r_mps, Real omega_r_radps) {
  using std::abs;
  const Real wn = natural_frequency(v_r_mps, omega_r_radps, g);
  return {Real(2) * zeta * wn, g * abs(v_r_mps), Real(2) * zeta * wn};
}

/// The gains in force at a sample for either mode.
inline Gains gains_at(const GainMode& mode, double v_r_mps, double omega_r_radps) {
  if (const auto* fixed = std::get_if<FixedGains>(&mode)) return {fixed->k1, fixed->k2, fixed->k3};
  const auto& s = std::get<ScheduledGains>(mode);
  return scheduled_gains(s.zeta, s.g, v_r_mps, omega_r_radps);  // Eqs. 21-22
}

/// Eqs. 13 and 17: u1 = u_r1 cos e3 + k1 e1, u2 = u_r2 + sign(u_r1) k2 e2 + k3 e3.
template <typename Real>
BodyVelocityT<Real> linear_tracking_law(Real v_r_mps, Real omega_r_radps, TrackingErrorT<Real> e,
                                        GainsT<Real> k) {
  using std::cos;
  if constexpr (std::is_same_v<Real, double>) {
    // The same sums, ordered for a closed loop: e1 and e2 come last (they wait for the measured
    // pose's rotation), e3's terms before them; cos e3 inline (sincos.hpp).
    const Real feedforward_v = v_r_mps * sincos_d(e.e3_rad).cos;
    const Real feedforward_w = omega_r_radps + k.k3 * e.e3_rad;
    return {feedforward_v + k.k1 * e.e1_m, feedforward_w + (sign_of(v_r_mps) * k.k2) * e.e2_m};
  } else {
    const Real v1 = -k.k1 * e.e1_m;                                       // Eq. 17, first row
    const Real v2 = -sign_of(v_r_mps) * k.k2 * e.e2_m - k.k3 * e.e3_rad;  // Eq. 17, second row
    return {v_r_mps * cos(e.e3_rad) - v1, omega_r_radps - v2};            // Eq. 13
  }
}

struct ControlOutput {
  BodyVelocity command;
  TrackingError error;
  Gains gains;  // the gains used at this sample (for laws without k1..k3: zeros)
};

/// The seam for control laws: the runner and the firmware only see this.
class TrackingController {
 public:
  virtual ~TrackingController() = default;
  virtual std::string_view name() const = 0;
  /// Forget any internal state (called before a run).
  virtual void reset() {}
  /// One control sample: reference at t_k, the pose the robot believes it has, the sample time.
  virtual ControlOutput step(const ReferenceSample& reference, const Pose& measured, double dt_s) = 0;
};

/// The paper's law ("linear"), fixed or scheduled gains.
class LinearTrackingController final : public TrackingController {
 public:
  explicit LinearTrackingController(GainMode mode) : mode_(mode) {}
  std::string_view name() const override { return "linear"; }
  /// Inline: a caller that holds the concrete type (a benchmark, a sweep) gets the whole step in
  /// registers; through TrackingController it is the same code behind one virtual call.
  ControlOutput step(const ReferenceSample& reference, const Pose& measured, double /*dt_s*/) override {
    ControlOutput out;
    out.error = tracking_error(reference.pose(), measured);               // Eq. 11
    out.gains = gains_at(mode_, reference.v_mps, reference.omega_radps);  // Table 1 or Eqs. 21-22
    out.command =
        linear_tracking_law(reference.v_mps, reference.omega_radps, out.error, out.gains);  // Eqs. 13, 17
    return out;
  }
  const GainMode& mode() const { return mode_; }

 private:
  GainMode mode_;
};

}  // namespace ts::core
