// The laws behind TrackingController: convergence on the paper's paths with the documented
// gains, nonlinear == linear for small errors, the MPC's wheel-speed constraint, the box QP, the
// registry's errors, and the float instantiations the firmware uses.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "trackstation/core/control_laws.hpp"
#include "trackstation/core/controller_registry.hpp"
#include "trackstation/core/metrics.hpp"
#include "trackstation/core/mpc.hpp"
#include "trackstation/core/runner.hpp"
#include "trackstation/fixtures/paper_paths.hpp"

namespace ts::core {
namespace {

struct LawCase {
  const char* law;
  const char* path;
  const char* plant;
};

RunResult run_law(const std::string& law, const Trajectory& t, Plant& plant,
                  const ControllerParameters& parameters = {}) {
  auto c = make_controller(law, parameters);
  return run_closed_loop(t, *c, plant, *t.robot_initial, DriveGeometry{});
}

class LawsOnPaperPaths : public ::testing::TestWithParam<LawCase> {};

TEST_P(LawsOnPaperPaths, ConvergeWithTheDocumentedGains) {
  const LawCase c = GetParam();
  const Trajectory t = std::string(c.path) == "square" ? testing::paper_square() : testing::paper_arcs();
  IdealPlant ideal(DriveGeometry{});
  RobotPlant robot(RobotProfile{}, 1);
  Plant& plant = std::string(c.plant) == "ideal" ? static_cast<Plant&>(ideal) : robot;
  const RunResult r = run_law(c.law, t, plant);
  ASSERT_EQ(r.samples.size(), t.samples.size());
  EXPECT_EQ(r.controller, c.law);
  const RunMetrics m = compute_metrics(r, t.sample_time_s, RobotLimits{});
  EXPECT_GE(m.run.max_position_error_m, 0.5 - 1e-9);  // it starts 0.5 m off
  EXPECT_LT(m.run.final_position_error_m, 0.05) << c.law;
  EXPECT_LT(m.run.final_abs_e3_rad, 0.1) << c.law;
  EXPECT_LT(m.run.rms_position_error_m, 0.25) << c.law;
  // Every leg or arc but the first ends close to the reference (the first starts 0.5 m off).
  for (std::size_t i = 1; i < m.segments.size(); ++i) {
    if (m.segments[i].samples == 0) continue;
    EXPECT_LT(m.segments[i].final_position_error_m, 0.1) << c.law << " " << m.segments[i].label;
  }
  std::cout << "[ metrics  ] " << c.law << " " << c.path << " " << c.plant << " rms "
            << m.run.rms_position_error_m << " max " << m.run.max_position_error_m << " final "
            << m.run.final_position_error_m << " sat " << m.run.saturated_time_s << "\n";
}

std::vector<LawCase> all_cases() {
  std::vector<LawCase> cases;
  for (const char* law : {"linear", "nonlinear", "kanayama", "periodic", "mpc", "pure-pursuit"}) {
    for (const char* path : {"square", "arcs"}) {
      for (const char* plant : {"ideal", "robot"}) cases.push_back({law, path, plant});
    }
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(EveryLawBothPathsBothPlants, LawsOnPaperPaths, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<LawCase>& param_info) {
                           std::string name = std::string(param_info.param.law) + "_" +
                                              param_info.param.path + "_" + param_info.param.plant;
                           for (char& ch : name) {
                             if (ch == '-') ch = '_';
                           }
                           return name;
                         });

TEST(NonlinearLaw, EqualsTheLinearLawForSmallErrors) {
  // sin(e3)/e3 -> 1: the two laws differ by k2 e2 (1 - sinc e3) ~ k2 e2 e3^2 / 6.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> small(-1e-3, 1e-3);
  for (const GainMode mode : {GainMode{FixedGains{}}, GainMode{ScheduledGains{}}}) {
    LinearTrackingController linear(mode);
    NonlinearTrackingController nonlinear(mode);
    for (int i = 0; i < 200; ++i) {
      const ReferenceSample ref{0.0, 1.0, 2.0, 0.3, i % 2 ? 0.1 : -0.2, 0.25 * small(rng) * 1e3};
      const Pose robot{ref.x_m + small(rng), ref.y_m + small(rng), ref.theta_rad + small(rng)};
      const ControlOutput a = linear.step(ref, robot, 0.1);
      const ControlOutput b = nonlinear.step(ref, robot, 0.1);
      const double e2 = std::abs(a.error.e2_m), e3 = std::abs(a.error.e3_rad);
      EXPECT_DOUBLE_EQ(a.command.v_mps, b.command.v_mps);
      EXPECT_NEAR(a.command.omega_radps, b.command.omega_radps, a.gains.k2 * e2 * e3 * e3 / 6 * 1.01 + 1e-15);
      EXPECT_EQ(a.gains.k1, b.gains.k1);
    }
  }
  // And for a large e3 they differ: sinc(pi/2) = 2/pi.
  const ReferenceSample ref{0.0, 0.0, 0.0, 0.0, 0.1, 0.0};
  const Pose robot{0.2, 0.0, -std::numbers::pi / 2};
  LinearTrackingController linear(FixedGains{});
  NonlinearTrackingController nonlinear(FixedGains{});
  const double lateral_linear = linear.step(ref, robot, 0.1).command.omega_radps - 0.8 * std::numbers::pi / 2;
  const double lateral_nonlinear =
      nonlinear.step(ref, robot, 0.1).command.omega_radps - 0.8 * std::numbers::pi / 2;
  EXPECT_NEAR(lateral_nonlinear / lateral_linear, 2 / std::numbers::pi, 1e-12);
}

TEST(NonlinearLaw, ClosedLoopMatchesLinearFromASmallOffset) {
  Trajectory t = testing::paper_arcs();
  t.robot_initial = Pose{t.samples[0].x_m + 0.002, t.samples[0].y_m - 0.002, t.samples[0].theta_rad + 0.002};
  IdealPlant a(DriveGeometry{}), b(DriveGeometry{});
  const RunResult lin = run_law("linear", t, a, {{"zeta", 0.2}, {"g", 30}});
  const RunResult non = run_law("nonlinear", t, b, {{"zeta", 0.2}, {"g", 30}});
  double worst = 0;
  for (std::size_t k = 0; k < lin.samples.size(); ++k) {
    worst = std::max(worst, std::hypot(lin.samples[k].pose.x_m - non.samples[k].pose.x_m,
                                       lin.samples[k].pose.y_m - non.samples[k].pose.y_m));
  }
  EXPECT_LT(worst, 1e-7);  // third order in errors of 2 mm
}

TEST(Laws, FloatInstantiationsAgreeWithDouble) {
  // The firmware runs these in float: same command to float precision.
  const TrackingErrorT<float> ef{0.05f, -0.1f, 0.4f};
  const TrackingError ed{0.05, -0.1, 0.4};
  const auto kf = kanayama_tracking_law(0.2f, 0.1f, ef, KanayamaGainsT<float>{});
  const auto kd = kanayama_tracking_law(0.2, 0.1, ed, KanayamaGains{});
  EXPECT_NEAR(kf.omega_radps, kd.omega_radps, 1e-5);
  const auto pf = periodic_tracking_law(0.2f, 0.1f, ef, PeriodicGainsT<float>{});
  const auto pd = periodic_tracking_law(0.2, 0.1, ed, PeriodicGains{});
  EXPECT_NEAR(pf.omega_radps, pd.omega_radps, 1e-5);
  const auto nf = nonlinear_tracking_law(0.2f, 0.1f, ef, GainsT<float>{0.8f, 3.0f, 0.8f});
  const auto nd = nonlinear_tracking_law(0.2, 0.1, ed, Gains{0.8, 3.0, 0.8});
  EXPECT_NEAR(nf.omega_radps, nd.omega_radps, 1e-5);
  const auto uf = pure_pursuit_law(PoseT<float>{1, 2, 0.3f}, 0.2f, 0.1f, PoseT<float>{0.9f, 2.1f, 0.2f},
                                   PurePursuitGainsT<float>{});
  const auto ud = pure_pursuit_law(Pose{1, 2, 0.3}, 0.2, 0.1, Pose{0.9, 2.1, 0.2}, PurePursuitGains{});
  EXPECT_NEAR(uf.v_mps, ud.v_mps, 1e-5);
  EXPECT_NEAR(uf.omega_radps, ud.omega_radps, 1e-4);
}

TEST(PeriodicLaw, LyapunovFunctionDecreases) {
  // V = ky/2 (e1^2 + e2^2) + (1 - cos e3): dV/dt = -kx ky e1^2 - ks sin^2 e3 along Eq. 12.
  const PeriodicGains k;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const double v_r = 0.3 * u(rng), w_r = 0.5 * u(rng);
    const TrackingError e{u(rng), u(rng), 3.0 * u(rng)};
    const BodyVelocity c = periodic_tracking_law(v_r, w_r, e, k);
    const double de1 = c.omega_radps * e.e2_m - c.v_mps + v_r * std::cos(e.e3_rad);  // Eq. 12
    const double de2 = -c.omega_radps * e.e1_m + v_r * std::sin(e.e3_rad);
    const double de3 = w_r - c.omega_radps;
    const double dV = k.ky * (e.e1_m * de1 + e.e2_m * de2) + std::sin(e.e3_rad) * de3;
    const double expected = -k.kx * k.ky * e.e1_m * e.e1_m - k.ks * std::pow(std::sin(e.e3_rad), 2);
    EXPECT_NEAR(dV, expected, 1e-12);
  }
}

TEST(PurePursuit, DrivesTheArcThroughTheGoalPoint) {
  // Robot on the reference, straight reference: goal straight ahead, no turn.
  const PurePursuitGains k{0.5, 0.8};
  const auto straight = pure_pursuit_law(Pose{0, 0, 0}, 0.2, 0.0, Pose{0, 0, 0}, k);
  EXPECT_DOUBLE_EQ(straight.v_mps, 0.2);
  EXPECT_DOUBLE_EQ(straight.omega_radps, 0.0);
  // 0.1 m to the right of it: goal at (0.5, 0.1) in the robot frame, kappa = 2 * 0.1 / 0.26.
  const auto offset = pure_pursuit_law(Pose{0, 0, 0}, 0.2, 0.0, Pose{0, -0.1, 0}, k);
  EXPECT_NEAR(offset.omega_radps, 0.2 * 2 * 0.1 / 0.26, 1e-12);
  // On a circle of radius 1 (v 0.2, w 0.2), robot on it: the goal lies on the same circle, so the
  // commanded curvature is the circle's.
  const auto circle = pure_pursuit_law(Pose{0, 0, 0}, 0.2, 0.2, Pose{0, 0, 0}, k);
  EXPECT_NEAR(circle.omega_radps / circle.v_mps, 1.0, 1e-12);
}

// ---------------------------------------------------------------------------------------------

TEST(BoxQp, MatchesEnumerationOfActiveSets) {
  // For small problems the optimum is the best feasible point over every pattern of
  // (free, lower, upper): an independent check of the active-set solver.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 4;
    Eigen::MatrixXd M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = u(rng);
    const Eigen::MatrixXd H = M * M.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd f(n), lo(n), hi(n);
    for (int i = 0; i < n; ++i) {
      f[i] = 3 * u(rng);
      lo[i] = -0.5 - 0.5 * std::abs(u(rng));
      hi[i] = 0.5 + 0.5 * std::abs(u(rng));
    }
    const BoxQpResult r = solve_box_qp(H, f, lo, hi, Eigen::VectorXd::Zero(n));
    ASSERT_TRUE(r.converged);
    const auto cost = [&](const Eigen::VectorXd& z) { return 0.5 * z.dot(H * z) + f.dot(z); };
    double best = 1e300;
    int patterns = 1;
    for (int i = 0; i < n; ++i) patterns *= 3;
    for (int p = 0; p < patterns; ++p) {
      std::vector<int> state(static_cast<std::size_t>(n));
      for (int i = 0, q = p; i < n; ++i, q /= 3) state[static_cast<std::size_t>(i)] = q % 3;
      Eigen::VectorXd z(n);
      std::vector<int> free;
      for (int i = 0; i < n; ++i) {
        const int s = state[static_cast<std::size_t>(i)];
        z[i] = s == 1 ? lo[i] : (s == 2 ? hi[i] : 0.0);
        if (s == 0) free.push_back(i);
      }
      if (!free.empty()) {
        const auto m = static_cast<Eigen::Index>(free.size());
        Eigen::MatrixXd Hff(m, m);
        Eigen::VectorXd rhs(m);
        for (Eigen::Index a = 0; a < m; ++a) {
          rhs[a] = -f[free[static_cast<std::size_t>(a)]];
          for (int j = 0; j < n; ++j) {
            if (state[static_cast<std::size_t>(j)] != 0)
              rhs[a] -= H(free[static_cast<std::size_t>(a)], j) * z[j];
          }
          for (Eigen::Index b = 0; b < m; ++b)
            Hff(a, b) = H(free[static_cast<std::size_t>(a)], free[static_cast<std::size_t>(b)]);
        }
        const Eigen::VectorXd zf = Hff.ldlt().solve(rhs);
        for (Eigen::Index a = 0; a < m; ++a) z[free[static_cast<std::size_t>(a)]] = zf[a];
      }
      if ((z.array() >= lo.array() - 1e-12).all() && (z.array() <= hi.array() + 1e-12).all())
        best = std::min(best, cost(z));
    }
    EXPECT_NEAR(cost(r.z), best, 1e-9) << "trial " << trial;
    EXPECT_TRUE((r.z.array() >= lo.array()).all() && (r.z.array() <= hi.array()).all());
  }
}

TEST(BoxQp, RejectsMismatchedSizesAndEmptyBoxes) {
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd f = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(solve_box_qp(H, Eigen::VectorXd::Zero(3), f, f, f), std::invalid_argument);
  EXPECT_THROW(solve_box_qp(H, f, Eigen::VectorXd::Constant(2, 1.0), f, f), std::invalid_argument);
}

TEST(Mpc, NeverCommandsAWheelSpeedAboveTheLimit) {
  // A fast path that the unconstrained law would drive beyond 0.6 m/s per wheel, from 1 m off.
  SegmentPath path{
      {0, 0, 0},
      {Straight{0.5, 4}, Arc{0.4, 1.5, 3}, Straight{0.55, 3}, Arc{0.3, -2.0, 2}, TurnInPlace{2.0, 2.5}}};
  Trajectory t = sample_segments(path, 0.1);
  t.robot_initial = Pose{-0.5, -1.0, 1.5};
  for (const double limit : {0.6, 0.35}) {
    IdealPlant plant(DriveGeometry{});
    const RunResult r = run_law("mpc", t, plant, {{"max_wheel_speed_mps", limit}});
    double highest = 0;
    for (const RunSample& s : r.samples) {
      const double w = std::max(std::abs(s.wheel_command.left_mps), std::abs(s.wheel_command.right_mps));
      EXPECT_LE(w, limit) << "t = " << s.reference.t_s;
      highest = std::max(highest, w);
    }
    EXPECT_GT(highest, 0.99 * limit);  // the bound is active: the test exercises the constraint
    // The linear law on the same run exceeds it (so the constraint matters).
    IdealPlant plant2(DriveGeometry{});
    const RunResult lin = run_law("linear", t, plant2);
    const RunMetrics m = compute_metrics(lin, 0.1, RobotLimits{limit, 1.0});
    EXPECT_GT(m.run.max_abs_wheel_command_mps, limit);
  }
}

TEST(Mpc, QpTerminatesAtEverySample) {
  auto c = make_controller("mpc");
  auto* mpc = dynamic_cast<MpcTrackingController*>(c.get());
  ASSERT_NE(mpc, nullptr);
  const Trajectory t = testing::paper_square();
  IdealPlant plant(DriveGeometry{});
  plant.reset(*t.robot_initial);
  mpc->reset();
  for (std::size_t k = 0; k + 1 < t.samples.size(); ++k) {
    const ControlOutput out = mpc->step(t.samples[k], plant.measured_pose(), 0.1);
    ASSERT_TRUE(mpc->last_converged()) << k;
    plant.advance(out.command, 0.1);
  }
}

TEST(Mpc, RejectsBadSettings) {
  MpcSettings s;
  s.horizon = 0;
  EXPECT_THROW(MpcTrackingController{s}, std::invalid_argument);
  s = {};
  s.r_v = 0;
  EXPECT_THROW(MpcTrackingController{s}, std::invalid_argument);
  s = {};
  s.q_e1 = s.q_e2 = s.q_e3 = 0;
  EXPECT_THROW(MpcTrackingController{s}, std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------

std::string error_of(const std::string& name, const ControllerParameters& p) {
  try {
    (void)make_controller(name, p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Registry, NamesInTheDocumentedOrder) {
  const std::vector<std::string> expected{"linear",   "nonlinear", "kanayama",
                                          "periodic", "mpc",       "pure-pursuit"};
  EXPECT_EQ(controller_names(), expected);
  for (const std::string& name : expected) {
    auto c = make_controller(name);
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(c->name(), name);
    ASSERT_TRUE(find_controller(name));
  }
  EXPECT_FALSE(find_controller("pid"));
  EXPECT_FALSE(find_controller("mpc")->in_firmware);
  EXPECT_TRUE(find_controller("kanayama")->in_firmware);
}

TEST(Registry, ClearErrors) {
  EXPECT_EQ(error_of("pid", {}),
            "unknown controller 'pid' (known: linear, nonlinear, kanayama, periodic, mpc, pure-pursuit)");
  EXPECT_EQ(error_of("kanayama", {{"kz", 1}}),
            "controller kanayama: unknown parameter 'kz' (parameters: kx, ky, ktheta)");
  EXPECT_EQ(error_of("kanayama", {{"ky", -1}}),
            "controller kanayama: parameter ky = -1: must be > 0 and <= 1e+06");
  EXPECT_EQ(error_of("linear", {{"k1", 1}, {"zeta", 0.3}}),
            "controller linear: give fixed gains (k1, k2, k3) or scheduled gains (zeta, g), not both");
  EXPECT_EQ(error_of("mpc", {{"horizon", 2.5}}),
            "controller mpc: parameter horizon = 2.5: must be an integer");
  EXPECT_EQ(error_of("mpc", {{"max_wheel_speed_mps", 0.9}}),
            "controller mpc: parameter max_wheel_speed_mps = 0.9: above the robot's limit 0.6 m/s");
  EXPECT_EQ(error_of("pure-pursuit", {{"kv", std::nan("")}}),
            "controller pure-pursuit: parameter kv = nan: not finite");
}

TEST(Registry, ParametersResolveWithDefaultsAndGainModes) {
  EXPECT_EQ(describe_parameters("linear", resolved_parameters("linear", {})), "k1=0.8,k2=3,k3=0.8");
  EXPECT_EQ(describe_parameters("nonlinear", resolved_parameters("nonlinear", {{"g", 20}})), "zeta=0.2,g=20");
  EXPECT_EQ(describe_parameters("kanayama", resolved_parameters("kanayama", {{"kx", 1}})),
            "kx=1,ky=30,ktheta=8");
  const GainMode scheduled = gains_from_parameters("linear", {{"zeta", 0.3}});
  ASSERT_TRUE(std::holds_alternative<ScheduledGains>(scheduled));
  EXPECT_EQ(std::get<ScheduledGains>(scheduled).zeta, 0.3);
  EXPECT_EQ(parameters_from_gains(FixedGains{1, 2, 3}),
            (ControllerParameters{{"k1", 1}, {"k2", 2}, {"k3", 3}}));
  EXPECT_THROW(gains_from_parameters("mpc", {}), std::invalid_argument);
}

}  // namespace
}  // namespace ts::core
