#pragma once
#include <cmath>
#include <numbers>

namespace ts::core {

/// Wraps an angle to (-pi, pi]. -pi maps to +pi.
template <typename Real>
Real wrap_to_pi(Real angle_rad) {
  constexpr Real pi = std::numbers::pi_v<Real>;
  constexpr Real two_pi = Real(2) * pi;
  if (angle_rad > -pi && angle_rad <= pi) return angle_rad;
  Real r = std::fmod(angle_rad + pi, two_pi);  // (-2pi, 2pi)
  if (r <= Real(0)) r += two_pi;               // (0, 2pi]
  return r - pi;                               // (-pi, pi]
}

/// Sign with sign(0) = 0 (used for sign(u_r1) in Eq. 17).
template <typename Real>
constexpr Real sign_of(Real value) {
  return value > Real(0) ? Real(1) : (value < Real(0) ? Real(-1) : Real(0));
}

constexpr double deg_to_rad(double deg) {
  return deg * std::numbers::pi / 180.0;
}
constexpr double rad_to_deg(double rad) {
  return rad * 180.0 / std::numbers::pi;
}

}  // namespace ts::core
