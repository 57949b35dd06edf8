#pragma once
// Gain design on the linearised tracking-error model (paper Eqs. 15, 17-22), with Eigen.
//
// Corrected Eq. 15 (the paper's Eq. 14 has sin e2 where sin e3 belongs):
//   de/dt = A e + B dv,  A = [[0, w_r, 0], [-w_r, 0, v_r], [0, 0, 0]],  B = [[1, 0], [0, 0], [0, 1]].
// Eq. 17: dv = K e, K = [[-k1, 0, 0], [0, -sign(v_r) k2, -k3]]; the closed loop is A + B K.

#include <array>
#include <complex>

#include <Eigen/Dense>

#include "trackstation/core/controller.hpp"

namespace ts::core {

struct LinearErrorModel {
  Eigen::Matrix3d A;
  Eigen::Matrix<double, 3, 2> B;
};

/// Eq. 15 at the operating point (v_r, omega_r).
LinearErrorModel linearised_error_model(double v_r_mps, double omega_r_radps);

/// Rank of [B, AB, A^2 B].
int controllability_rank(const LinearErrorModel& model);

/// Eq. 17's matrix.
Eigen::Matrix<double, 2, 3> feedback_matrix(const Gains& gains, double v_r_mps);

/// A + B K.
Eigen::Matrix3d closed_loop_matrix(const LinearErrorModel& model, const Eigen::Matrix<double, 2, 3>& K);

/// Corrected Eq. 19: coefficients {1, k1 + k3, k1 k3 + k2 |v_r| + w_r^2, k1 k2 |v_r| + k3 w_r^2}.
std::array<double, 4> characteristic_polynomial(const Gains& gains, double v_r_mps, double omega_r_radps);

/// Eq. 18 expanded: (s + 2 zeta wn)(s^2 + 2 zeta wn s + wn^2).
std::array<double, 4> desired_polynomial(double zeta, double wn_radps);

struct GainDesignReport {
  double v_r_mps{0}, omega_r_radps{0};
  Gains gains;
  double wn_radps{0};  // Eq. 22 for scheduled gains; for fixed gains the wn they imply, (k1 + k3) / (4 zeta)
  int controllability_rank{0};
  std::array<std::complex<double>, 3> poles{};
  bool stable{false};  // every pole strictly in the left half-plane
  double max_abs_omega_r_radps{0};
  bool wn_covers_omega_r{false};  // wn >= max |omega_r| (Section IV)
};

/// Evaluates the design at one operating point; max_abs_omega_r is the trajectory's max |w_r|.
/// For fixed gains, zeta_for_fixed gives the damping used to state the implied wn.
GainDesignReport design_report(const GainMode& mode, double v_r_mps, double omega_r_radps,
                               double max_abs_omega_r_radps, double zeta_for_fixed = 0.2);

}  // namespace ts::core
