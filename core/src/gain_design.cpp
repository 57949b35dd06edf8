#include "trackstation/core/gain_design.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace ts::core {

LinearErrorModel linearised_error_model(double v_r_mps, double omega_r_radps) {
  LinearErrorModel m;
  m.A << 0.0, omega_r_radps, 0.0,    //
      -omega_r_radps, 0.0, v_r_mps,  //
      0.0, 0.0, 0.0;
  m.B << 1.0, 0.0,  //
      0.0, 0.0,     //
      0.0, 1.0;
  return m;
}

int controllability_rank(const LinearErrorModel& model) {
  Eigen::Matrix<double, 3, 6> c;
  c << model.B, model.A * model.B, model.A * model.A * model.B;
  Eigen::FullPivLU<Eigen::Matrix<double, 3, 6>> lu(c);
  lu.setThreshold(1e-12);
  return static_cast<int>(lu.rank());
}

Eigen::Matrix<double, 2, 3> feedback_matrix(const Gains& gains, double v_r_mps) {
  Eigen::Matrix<double, 2, 3> K;
  K << -gains.k1, 0.0, 0.0,  //
      0.0, -sign_of(v_r_mps) * gains.k2, -gains.k3;
  return K;
}

Eigen::Matrix3d closed_loop_matrix(const LinearErrorModel& model, const Eigen::Matrix<double, 2, 3>& K) {
  return model.A + model.B * K;
}

std::array<double, 4> characteristic_polynomial(const Gains& k, double v_r_mps, double omega_r_radps) {
  const double v = std::abs(v_r_mps), w2 = omega_r_radps * omega_r_radps;
  return {1.0, k.k1 + k.k3, k.k1 * k.k3 + k.k2 * v + w2, k.k1 * k.k2 * v + k.k3 * w2};
}

std::array<double, 4> desired_polynomial(double zeta, double wn) {
  // (s + 2 zeta wn)(s^2 + 2 zeta wn s + wn^2)
  return {1.0, 4.0 * zeta * wn, 4.0 * zeta * zeta * wn * wn + wn * wn, 2.0 * zeta * wn * wn * wn};
}

GainDesignReport design_report(const GainMode& mode, double v_r_mps, double omega_r_radps,
                               double max_abs_omega_r_radps, double zeta_for_fixed) {
  GainDesignReport r;
  r.v_r_mps = v_r_mps;
  r.omega_r_radps = omega_r_radps;
  r.gains = gains_at(mode, v_r_mps, omega_r_radps);
  if (const auto* s = std::get_if<ScheduledGains>(&mode)) {
    r.wn_radps = natural_frequency(v_r_mps, omega_r_radps, s->g);
  } else {
    r.wn_radps = (r.gains.k1 + r.gains.k3) / (4.0 * zeta_for_fixed);
  }
  const LinearErrorModel model = linearised_error_model(v_r_mps, omega_r_radps);
  r.controllability_rank = controllability_rank(model);
  const Eigen::Matrix3d closed = closed_loop_matrix(model, feedback_matrix(r.gains, v_r_mps));
  Eigen::EigenSolver<Eigen::Matrix3d> solver(closed, false);
  const auto values = solver.eigenvalues();
  r.stable = true;
  for (int i = 0; i < 3; ++i) {
    r.poles[static_cast<std::size_t>(i)] = values[i];
    if (!(values[i].real() < 0.0)) r.stable = false;
  }
  r.max_abs_omega_r_radps = max_abs_omega_r_radps;
  r.wn_covers_omega_r = r.wn_radps >= max_abs_omega_r_radps;
  return r;
}

}  // namespace ts::core
