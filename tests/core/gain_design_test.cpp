#include "trackstation/core/gain_design.hpp"

#include <gtest/gtest.h>

namespace ts::core {
namespace {

/// Monic characteristic polynomial of a 3x3 matrix from its eigenvalues.
std::array<double, 4> poly_from_matrix(const Eigen::Matrix3d& m) {
  Eigen::EigenSolver<Eigen::Matrix3d> es(m, false);
  const auto l = es.eigenvalues();
  const std::complex<double> c2 = -(l[0] + l[1] + l[2]);
  const std::complex<double> c1 = l[0] * l[1] + l[0] * l[2] + l[1] * l[2];
  const std::complex<double> c0 = -(l[0] * l[1] * l[2]);
  return {1.0, c2.real(), c1.real(), c0.real()};
}

TEST(GainDesign, LinearisedModelIsCorrectedEq15) {
  const LinearErrorModel m = linearised_error_model(0.2, 0.3);
  Eigen::Matrix3d A;
  A << 0, 0.3, 0, -0.3, 0, 0.2, 0, 0, 0;
  EXPECT_TRUE(m.A.isApprox(A));
  EXPECT_EQ(m.B(0, 0), 1.0);
  EXPECT_EQ(m.B(2, 1), 1.0);
  EXPECT_EQ(m.B(1, 0), 0.0);
}

TEST(GainDesign, ControllableUnlessTheReferenceStandsStill) {
  EXPECT_EQ(controllability_rank(linearised_error_model(0.1, 0.0)), 3);
  EXPECT_EQ(controllability_rank(linearised_error_model(0.0, 0.3)), 3);
  EXPECT_EQ(controllability_rank(linearised_error_model(-0.2, 0.1)), 3);
  EXPECT_LT(controllability_rank(linearised_error_model(0.0, 0.0)), 3);
}

TEST(GainDesign, ClosedLoopPolynomialIsCorrectedEq19) {
  for (double v : {0.1, -0.2, 0.5}) {
    for (double w : {0.0, 0.3, -0.14}) {
      const Gains k{0.8, 3.0, 0.5};
      const LinearErrorModel m = linearised_error_model(v, w);
      const auto from_matrix = poly_from_matrix(closed_loop_matrix(m, feedback_matrix(k, v)));
      const auto formula = characteristic_polynomial(k, v, w);
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(from_matrix[i], formula[i], 1e-9) << "v=" << v << " w=" << w;
    }
  }
}

TEST(GainDesign, ScheduledGainsPlaceThePolesOfEq18) {
  // Eqs. 20-22: with k1 = k3 = 2 zeta wn and k2 = g |v_r| the polynomial equals Eq. 18.
  for (double v : {0.1, 0.2, -0.3}) {
    for (double w : {0.0, 0.287, -0.14}) {
      const double zeta = 0.2, g = 30.0;
      const Gains k = gains_at(ScheduledGains{zeta, g}, v, w);
      const auto actual = characteristic_polynomial(k, v, w);
      const auto desired = desired_polynomial(zeta, natural_frequency(v, w, g));
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(actual[i], desired[i], 1e-12);
    }
  }
}

TEST(GainDesign, Table1GainsAreStableOnTheSquare) {
  const GainDesignReport r = design_report(FixedGains{}, 0.1, 0.0, 0.0);
  EXPECT_EQ(r.controllability_rank, 3);
  EXPECT_TRUE(r.stable);
  EXPECT_NEAR(r.wn_radps, 2.0, 1e-12);  // Table 1's wn, implied by k1 = 2 zeta wn with zeta = 0.2
  EXPECT_TRUE(r.wn_covers_omega_r);
  // s^3 + 1.6 s^2 + 0.94 s + 0.24
  const auto p = characteristic_polynomial(r.gains, 0.1, 0.0);
  EXPECT_NEAR(p[1], 1.6, 1e-12);
  EXPECT_NEAR(p[2], 0.94, 1e-12);
  EXPECT_NEAR(p[3], 0.24, 1e-12);
}

TEST(GainDesign, ScheduledOnTheSquareGivesWn0548AndPolesAtMinus2ZetaWn) {
  const GainDesignReport r = design_report(ScheduledGains{0.2, 30.0}, 0.1, 0.0, 0.0);
  EXPECT_NEAR(r.wn_radps, 0.5477225575, 1e-9);
  EXPECT_TRUE(r.stable);
  bool found_real = false;
  for (const auto& pole : r.poles)
    if (std::abs(pole.imag()) < 1e-9)
      found_real = found_real || std::abs(pole.real() + 2 * 0.2 * r.wn_radps) < 1e-9;
  EXPECT_TRUE(found_real);
}

TEST(GainDesign, WarnsWhenWnIsBelowTheLargestOmegaR) {
  const GainDesignReport r = design_report(ScheduledGains{0.2, 1.0}, 0.1, 0.0, 0.3);
  EXPECT_FALSE(r.wn_covers_omega_r);  // wn = 0.1 < 0.3
}

TEST(GainDesign, NegativeGainIsUnstable) {
  EXPECT_FALSE(design_report(FixedGains{-0.5, 3.0, 0.8}, 0.1, 0.0, 0.0).stable);
}

}  // namespace
}  // namespace ts::core
