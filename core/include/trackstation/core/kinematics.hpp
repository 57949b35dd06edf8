#pragma once
// Differential-drive kinematics (paper Section III, Eqs. 1-4 and 6).
// Pure functions; time is always an argument. Templated on the scalar so the
// firmware can use float while the station uses double.

#include <cmath>
#include <numbers>
#include <type_traits>

#include "trackstation/core/sincos.hpp"

namespace ts::core {

template <typename Real>
struct PoseT {
  Real x_m{0};
  Real y_m{0};
  Real theta_rad{0};
};
using Pose = PoseT<double>;

/// Body velocity of the robot: tangential v [m/s] and angular omega [rad/s].
template <typename Real>
struct BodyVelocityT {
  Real v_mps{0};
  Real omega_radps{0};
};
using BodyVelocity = BodyVelocityT<double>;

/// Rim speed of each driven wheel [m/s] (wheel angular speed times wheel radius).
template <typename Real>
struct WheelSpeedsT {
  Real left_mps{0};
  Real right_mps{0};
};
using WheelSpeeds = WheelSpeedsT<double>;

/// Geometry of the drive: L (distance between the driven wheels) and wheel radius.
struct DriveGeometry {
  double wheel_base_m{0.4};     // paper Section II: L = 0.4 m
  double wheel_radius_m{0.08};  // paper Section II: r = 0.08 m
};

/// Eqs. 1-2: v_l = v - omega L / 2, v_r = v + omega L / 2.
template <typename Real>
constexpr WheelSpeedsT<Real> wheel_speeds_from_body(BodyVelocityT<Real> body, Real wheel_base_m) {
  const Real half = body.omega_radps * wheel_base_m / Real(2);
  return {body.v_mps - half, body.v_mps + half};
}

/// Eqs. 3-4: v = (v_l + v_r) / 2, omega = (v_r - v_l) / L.
template <typename Real>
constexpr BodyVelocityT<Real> body_from_wheel_speeds(WheelSpeedsT<Real> wheels, Real wheel_base_m) {
  return {(wheels.left_mps + wheels.right_mps) / Real(2),
          (wheels.right_mps - wheels.left_mps) / wheel_base_m};
}

/// Wheel angular speed [rad/s] from rim speed [m/s] and back.
constexpr double wheel_radps_from_mps(double rim_mps, double wheel_radius_m) {
  return rim_mps / wheel_radius_m;
}
constexpr double wheel_mps_from_radps(double radps, double wheel_radius_m) {
  return radps * wheel_radius_m;
}

/// Eq. 6: time derivative of the pose, (x', y', theta') = (v cos theta, v sin theta, omega).
template <typename Real>
PoseT<Real> pose_derivative(PoseT<Real> pose, BodyVelocityT<Real> body) {
  using std::cos;
  using std::sin;
  return {body.v_mps * cos(pose.theta_rad), body.v_mps * sin(pose.theta_rad), body.omega_radps};
}

/// The change of the pose over dt_s from heading theta_rad with (v, omega) held constant: Eq. 6
/// integrated exactly (an arc or a straight line). Returned as a pose increment (dx, dy, dtheta).
template <typename Real>
PoseT<Real> arc_increment(Real theta_rad, BodyVelocityT<Real> body, Real dt_s) {
  using std::abs;
  using std::cos;
  using std::sin;
  const Real dtheta = body.omega_radps * dt_s;
  const Real ds = body.v_mps * dt_s;
  // Midpoint heading with the sinc factor: exact for an arc, well conditioned as omega -> 0.
  const Real half = dtheta / Real(2);
  const Real heading = theta_rad + half;
  if constexpr (std::is_same_v<Real, float>) {
    // Single precision (the firmware's odometry, every millisecond): one reduction for both of the
    // heading, the chord factor from its series (sincos.hpp).
    const Real chord = ds * sinc_f(half);
    const SinCosT<float> h = sincos_f(heading);
    return {chord * h.cos, chord * h.sin, dtheta};
  } else if constexpr (std::is_same_v<Real, double>) {
    // Double precision (the ideal plant, the robot plant's truth, trajectories), inline
    // (sincos.hpp). The heading's sine and cosine by angle addition from theta's and the half
    // increment's: theta is known before the command, so only the short kernels of the small half
    // angle wait for it (in a closed loop the step is a chain of dependent operations).
    const Real half_now = body.omega_radps * (dt_s / Real(2));  // = half, one multiplication sooner
    const SinCosT<double> t = sincos_d(theta_rad);
    const SinCosT<double> h = sincos_d(half_now);
    // sinc_d's own branches, sharing h beyond pi/4 (a smaller step: the compiler inlines more of it).
    const Real sinc = abs(half_now) <= Real(0.78539816339744828) ? sinc_d(half_now) : h.sin / half_now;
    const Real cos_heading = t.cos * h.cos - t.sin * h.sin;
    const Real sin_heading = t.sin * h.cos + t.cos * h.sin;
    return {ds * sinc * cos_heading, ds * sinc * sin_heading, dtheta};
  } else {
    const Real sinc = abs(half) < Real(1e-4) ? Real(1) - half * half / Real(6) : sin(half) / half;
    return {ds * sinc * cos(heading), ds * sinc * sin(heading), dtheta};
  }
}

/// Eq. 6 integrated exactly over dt_s with (v, omega) held constant (an arc or a straight line).
template <typename Real>
PoseT<Real> integrate_exact(PoseT<Real> pose, BodyVelocityT<Real> body, Real dt_s) {
  const PoseT<Real> d = arc_increment(pose.theta_rad, body, dt_s);
  return {pose.x_m + d.x_m, pose.y_m + d.y_m, pose.theta_rad + d.theta_rad};
}

/// Eq. 6 integrated by one forward-Euler step (the textbook discretisation).
template <typename Real>
PoseT<Real> integrate_euler(PoseT<Real> pose, BodyVelocityT<Real> body, Real dt_s) {
  const PoseT<Real> d = pose_derivative(pose, body);
  return {pose.x_m + d.x_m * dt_s, pose.y_m + d.y_m * dt_s, pose.theta_rad + d.theta_rad * dt_s};
}

}  // namespace ts::core
