// The robot application on the host backend, driven through the bridge's serial side.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "station.hpp"
#include "trackstation/core/angles.hpp"
#include "trackstation/core/controller.hpp"
#include "trackstation/core/controller_registry.hpp"
#include "trackstation/core/plant.hpp"
#include "trackstation/core/runner.hpp"
#include "trackstation/core/trajectory.hpp"
#include "trackstation/firmware/hal/random.hpp"
#include "trackstation/firmware/host_random.hpp"
#include "trackstation/link/wire.hpp"

namespace ts::firmware {
namespace {

using testing::Station;
using testing::wire_samples;
constexpr double kPi = std::numbers::pi;
constexpr std::uint8_t kRobot = link::address::robot(0);

/// Section V: from (0, 0, 0) at 0.1 m/s, heading +90 deg at 20, 40 and 60 s, 80 s, Ts 0.1 s.
core::Trajectory paper_square() {
  core::SegmentPath path{{0, 0, 0},
                         {core::Straight{0.1, 20}, core::HeadingChange{kPi / 2}, core::Straight{0.1, 20},
                          core::HeadingChange{kPi / 2}, core::Straight{0.1, 20}, core::HeadingChange{kPi / 2},
                          core::Straight{0.1, 20}}};
  return core::sample_segments(path, 0.1);
}

const core::Pose kInitial{0, -0.5, 0};

host::HostSystemConfig config(std::uint64_t seed = 1) {
  host::HostSystemConfig c;
  c.seed = seed;
  c.initial_pose = kInitial;
  return c;
}

link::StartRun start_for(std::uint32_t hash, const core::Pose& p = kInitial) {
  return link::StartRun{hash, static_cast<float>(p.x_m), static_cast<float>(p.y_m),
                        static_cast<float>(p.theta_rad)};
}

link::ParameterValues fixed_paper_gains() {
  link::ParameterValues v;
  v.gain_mode = link::GainMode::kFixed;
  v.gain_a = 0.8f;
  v.gain_b = 3.0f;
  v.gain_c = 0.8f;
  v.sample_time_ms = 100;
  v.max_wheel_speed_mmps = 600;
  v.max_wheel_accel_mmps2 = 1000;
  return v;
}

std::vector<link::RobotState> states(const Station& s) {
  std::vector<link::RobotState> out;
  for (const auto& t : s.statuses) out.push_back(t.msg.state);
  return out;
}

/// Uploads the square and starts it; returns the hash.
std::uint32_t load_and_start(Station& station, const std::vector<link::TrajectorySampleWire>& samples) {
  EXPECT_TRUE(station.upload(samples, 100, 1));
  const std::uint32_t hash = link::trajectory_hash(100, samples);
  station.send(start_for(hash));
  EXPECT_TRUE(station.run_until([&] { return station.last_state() == link::RobotState::kRunning; }, 200));
  return hash;
}

// ---------------------------------------------------------------------------------------------

TEST(RobotApp, SaysHelloOnStartAndAnswersHelloAndHeartbeatsAt5Hz) {
  host::HostSystem system(config());
  Station station(system, kRobot, 0x5EED0001u, false);
  station.run_ms(100);
  // The bridge's and the robot's hello on start.
  ASSERT_EQ(station.hellos.size(), 2u);
  const auto robot_hello = std::find_if(station.hellos.begin(), station.hellos.end(),
                                        [](const auto& h) { return h.source == kRobot; });
  ASSERT_NE(robot_hello, station.hellos.end());
  EXPECT_EQ(robot_hello->msg.protocol_version, link::kProtocolVersion);
  EXPECT_TRUE(robot_hello->msg.capabilities & link::capability::kTrajectoryUpload);
  EXPECT_TRUE(robot_hello->msg.capabilities & link::capability::kControllerSelection);
  EXPECT_EQ(robot_hello->msg.robot_id, 0);

  EXPECT_EQ(robot_hello->msg.station_id, 0u);  // the boot Hello is for nobody
  EXPECT_EQ(robot_hello->msg.session_address, 0);
  EXPECT_FALSE(system.robot().owner_address().has_value());

  ASSERT_TRUE(station.greet());
  ASSERT_EQ(station.hellos.size(), 4u);  // the bridge's answer and the robot's
  EXPECT_EQ(station.hellos.back().source, kRobot);
  EXPECT_EQ(station.hellos.back().msg.station_id, station.station_id());
  EXPECT_EQ(station.hellos.back().msg.session_address, link::address::kSessionFirst);
  EXPECT_EQ(system.robot().owner_address(), link::address::kSessionFirst);

  const std::size_t before = station.robot_heartbeats.size();
  station.run_ms(2000);
  EXPECT_EQ(station.robot_heartbeats.size() - before, 10u);  // 5 Hz
  // The heartbeat echoes the last sequence the robot saw from the station.
  EXPECT_GT(station.robot_heartbeats.back().msg.uptime_ms, 2000u);
  EXPECT_EQ(station.counters().crc_errors, 0u);
  EXPECT_EQ(station.counters().lost_frames, 0u);
}

// Regression (issue 13): the robot answered a Hello with its Hello only, so a station that just
// connected showed the robot's state as "unknown" until a run started. It answers with its Status too.
TEST(RobotApp, AnswersHelloWithItsHelloAndItsStatus) {
  host::HostSystem system(config());
  Station station(system, kRobot, 0x5EED0001u, false);
  station.run_ms(100);
  EXPECT_TRUE(station.statuses.empty());  // nobody asked yet
  ASSERT_TRUE(station.greet());
  station.run_ms(100);
  ASSERT_EQ(station.hellos.size(), 4u);  // both boot Hellos, the bridge's and the robot's answers
  ASSERT_EQ(station.statuses.size(), 1u);
  EXPECT_EQ(station.statuses.back().source, kRobot);
  EXPECT_EQ(station.statuses.back().msg.state, link::RobotState::kIdle);
  EXPECT_EQ(station.statuses.back().msg.faults, 0);
  EXPECT_GE(station.statuses.back().at_ms, station.hellos.back().at_ms);  // after its Hello

  // After a run the heartbeat loss aborted, the greeting says so, faults included.
  const auto samples = wire_samples(paper_square());
  load_and_start(station, samples);
  station.run_ms(1000);
  station.heartbeats = false;
  ASSERT_TRUE(station.run_until([&] { return station.last_state() == link::RobotState::kAborted; }, 2000));
  station.run_ms(1000);
  const std::size_t before = station.statuses.size();
  station.heartbeats = true;
  ASSERT_TRUE(station.greet());  // the silence freed the robot at rest: the same station takes it again
  station.run_ms(100);
  ASSERT_EQ(station.statuses.size(), before + 1);
  EXPECT_EQ(station.statuses.back().msg.state, link::RobotState::kAborted);
  EXPECT_EQ(station.statuses.back().msg.faults, link::fault::kHeartbeatTimeout);
}

TEST(RobotApp, SetParametersIsReadBackAndInvalidOnesAreRefused) {
  host::HostSystem system(config());
  Station station(system);
  station.run_ms(50);
  station.send(link::GetParameters{});
  station.run_ms(100);
  ASSERT_EQ(station.parameters.size(), 1u);
  EXPECT_EQ(station.parameters.back().msg.values, fixed_paper_gains());  // defaults: Table 1, the profile

  link::ParameterValues scheduled = fixed_paper_gains();
  scheduled.gain_mode = link::GainMode::kScheduled;
  scheduled.gain_a = 0.2f;
  scheduled.gain_b = 30.0f;
  scheduled.gain_c = 0.0f;
  scheduled.sample_time_ms = 50;
  scheduled.max_wheel_speed_mmps = 400;
  station.send(link::SetParameters{scheduled});
  station.run_ms(100);
  ASSERT_EQ(station.parameters.size(), 2u);
  EXPECT_EQ(station.parameters.back().msg.values, scheduled);
  EXPECT_TRUE(station.statuses.empty());

  for (auto bad : {fixed_paper_gains(), fixed_paper_gains(), fixed_paper_gains(), fixed_paper_gains()}) {
    static int i = 0;
    if (i == 0) bad.gain_b = -1.0f;
    if (i == 1) bad.sample_time_ms = 0;
    if (i == 2) bad.max_wheel_speed_mmps = 700;  // above the motor driver's limit
    if (i == 3) bad.gain_c = 0.0f;
    ++i;
    station.send(link::SetParameters{bad});
    station.run_ms(100);
    EXPECT_EQ(station.parameters.back().msg.values, scheduled) << "case " << i;  // unchanged
    ASSERT_FALSE(station.statuses.empty());
    EXPECT_EQ(station.statuses.back().msg.faults, link::fault::kInvalidParameters);
    EXPECT_EQ(station.statuses.back().msg.state, link::RobotState::kIdle);
  }
}

TEST(RobotApp, StartIsRefusedWithoutTheMatchingHash) {
  host::HostSystem system(config());
  Station station(system);
  const auto samples = wire_samples(paper_square());
  station.send(start_for(0x12345678));  // nothing held
  station.run_ms(100);
  ASSERT_EQ(station.statuses.size(), 1u);
  EXPECT_EQ(station.statuses.back().msg.state, link::RobotState::kIdle);
  EXPECT_EQ(station.statuses.back().msg.faults, link::fault::kTrajectoryHash);

  ASSERT_TRUE(station.upload(samples, 100, 7));
  station.run_ms(50);  // the Status follows the UploadResult
  EXPECT_EQ(station.last_state(), link::RobotState::kLoaded);
  const std::uint32_t hash = link::trajectory_hash(100, samples);
  station.send(start_for(hash ^ 1u));
  station.run_ms(200);
  EXPECT_EQ(station.statuses.back().msg.state, link::RobotState::kLoaded);
  EXPECT_EQ(station.statuses.back().msg.faults, link::fault::kTrajectoryHash);
  EXPECT_TRUE(station.telemetry.empty());
  EXPECT_LT(std::abs(system.wheel_speeds().left_mps), 1e-12);
}

/// Section VI, second path: 0.2 m/s, omega rows until 15, 27, 36, 47.2 s; reference from (0, 0, -0.2).
core::Trajectory paper_arcs() {
  core::ArcSequence seq{{0, 0, -0.2}, 0.2, {{15, 0.025}, {27, 0.30}, {36, -0.14}, {47.2, 0.287}}};
  return core::sample_segments(core::to_segment_path(seq), 0.1);
}

struct MatchCase {
  const char* name;
  core::Trajectory (*trajectory)();
  bool scheduled;
  double slip;  // constant slip fraction (both wheels), plus half of it extra on the left
  std::uint64_t seed;
  const char* controller = "linear";  // the law selected by the parameters' controller id
};

/// The wire parameters of `law` with core's defaults (docs/controllers.md).
link::ParameterValues wire_parameters(const std::string& law, bool scheduled) {
  link::ParameterValues v = fixed_paper_gains();
  if (scheduled) {
    v.gain_mode = link::GainMode::kScheduled;
    v.gain_a = 0.2f;  // Table 1: zeta 0.2, g 30
    v.gain_b = 30.0f;
    v.gain_c = 0.0f;
  }
  const core::ControllerParameters p = core::resolved_parameters(law, {});
  if (law == "nonlinear") v.controller = link::ControllerId::kNonlinear;
  if (law == "kanayama") {
    v.controller = link::ControllerId::kKanayama;
    v.gain_a = static_cast<float>(p.at("kx"));
    v.gain_b = static_cast<float>(p.at("ky"));
    v.gain_c = static_cast<float>(p.at("ktheta"));
  }
  if (law == "periodic") {
    v.controller = link::ControllerId::kPeriodic;
    v.gain_a = static_cast<float>(p.at("kx"));
    v.gain_b = static_cast<float>(p.at("ky"));
    v.gain_c = static_cast<float>(p.at("ks"));
  }
  if (law == "pure-pursuit") {
    v.controller = link::ControllerId::kPurePursuit;
    v.gain_a = static_cast<float>(p.at("lookahead_m"));
    v.gain_b = static_cast<float>(p.at("kv"));
    v.gain_c = 0.0f;
  }
  return v;
}

class MatchesCore : public ::testing::TestWithParam<MatchCase> {};

TEST_P(MatchesCore, TelemetryEqualsCoreClosedLoopOnTheRobotPlant) {
  const MatchCase& c = GetParam();
  const core::Trajectory trajectory = c.trajectory();
  const auto samples = wire_samples(trajectory);
  host::HostSystemConfig cfg = config(c.seed);
  cfg.profile.disturbances.wheel_slip_fraction = c.slip;
  cfg.profile.disturbances.wheel_slip_left_extra = c.slip / 2;
  host::HostSystem system(cfg);
  Station station(system);
  station.run_ms(20);
  if (c.scheduled || std::string(c.controller) != "linear") {
    const link::ParameterValues v = wire_parameters(c.controller, c.scheduled);
    station.send(link::SetParameters{v});
    ASSERT_TRUE(station.run_until([&] { return !station.parameters.empty(); }, 200));
    ASSERT_EQ(station.parameters.back().msg.values, v);
  }
  std::vector<core::Pose> odometry;  // the robot's odometry after every millisecond, unquantised
  const std::uint32_t log_from_ms = system.now_ms() + 1;
  std::vector<core::Pose> truth;  // and the ground truth
  station.on_step = [&] {
    odometry.push_back(system.odometry_pose());
    truth.push_back(system.true_pose());
  };
  load_and_start(station, samples);
  const std::uint32_t running_seen_ms = station.statuses.back().at_ms;
  ASSERT_TRUE(station.run_until([&] { return station.last_state() == link::RobotState::kFinished; }, 90000));
  station.run_ms(300);

  // core's closed loop, same profile, seed and initial pose.
  core::RobotPlant plant(cfg.profile, c.seed);
  core::ControllerParameters parameters;
  if (c.scheduled) parameters = {{"zeta", 0.2}, {"g", 30.0}};
  const auto controller = core::make_controller(c.controller, parameters);
  const core::RunResult run =
      core::run_closed_loop(trajectory, *controller, plant, kInitial, core::DriveGeometry{});

  // Unquantised: the robot's odometry at its control samples (find the millisecond the run started:
  // the Status left the robot one radio latency plus its serial time before it was seen).
  auto odometry_error = [&](std::uint32_t start_ms) {
    double worst = 0;
    for (std::size_t k = 0; k < run.samples.size(); ++k) {
      const std::size_t at = start_ms + k * 100 - log_from_ms;  // odometry[0] is after log_from_ms
      if (at >= odometry.size()) return 1e9;
      const core::Pose& p = odometry[at];
      const core::Pose& q = run.samples[k].pose;
      worst = std::max({worst, std::abs(p.x_m - q.x_m), std::abs(p.y_m - q.y_m),
                        std::abs(p.theta_rad - q.theta_rad) * 0.2});  // heading as rim travel (L/2)
    }
    return worst;
  };
  double odo_error = 1e9;
  std::uint32_t start_ms = 0;
  for (std::uint32_t s = running_seen_ms - 60; s <= running_seen_ms; ++s) {
    const double e = odometry_error(s);
    if (e < odo_error) {
      odo_error = e;
      start_ms = s;
    }
  }
  double truth_error = 0;  // slip acts on the ground truth only
  for (std::size_t k = 0; k < run.samples.size(); ++k) {
    const core::Pose& p = truth[start_ms + k * 100 - log_from_ms];
    const core::Pose& q = run.samples[k].true_pose;
    truth_error = std::max({truth_error, std::abs(p.x_m - q.x_m), std::abs(p.y_m - q.y_m)});
  }
  std::printf("%s: ground truth vs core: %.3g m\n", c.name, truth_error);
  EXPECT_LE(truth_error, 4 * 2.0 * kPi * 0.08 / core::RobotProfile{}.counts_per_wheel_rev());
  const double mpc = 2.0 * kPi * 0.08 / core::RobotProfile{}.counts_per_wheel_rev();
  std::printf("%s: unquantised odometry vs core: %.3g m (%.2f encoder counts)\n", c.name, odo_error,
              odo_error / mpc);
  EXPECT_LE(odo_error, 4 * mpc);

  ASSERT_EQ(station.telemetry.size(), run.samples.size());
  double dpos = 0, dtheta = 0, dref = 0, dcmd_v = 0, dcmd_w = 0, dwheel = 0, de12 = 0, de3 = 0;
  for (std::size_t k = 0; k < run.samples.size(); ++k) {
    const link::TelemetrySample& t = station.telemetry[k];
    const core::RunSample& s = run.samples[k];
    ASSERT_EQ(t.t_ms, k * 100u);
    dpos = std::max({dpos, std::abs(t.x_m - s.pose.x_m), std::abs(t.y_m - s.pose.y_m)});
    dtheta = std::max(dtheta, std::abs(core::wrap_to_pi(t.theta_rad - s.pose.theta_rad)));
    dref = std::max({dref, std::abs(t.ref_x_m - s.reference.x_m), std::abs(t.ref_y_m - s.reference.y_m),
                     std::abs(core::wrap_to_pi(t.ref_theta_rad - s.reference.theta_rad))});
    dcmd_v = std::max(dcmd_v, std::abs(t.v_cmd_mps - s.control.command.v_mps));
    dcmd_w = std::max(dcmd_w, std::abs(t.omega_cmd_radps - s.control.command.omega_radps));
    dwheel = std::max({dwheel, std::abs(t.wheel_left_mps - s.wheel_measured.left_mps),
                       std::abs(t.wheel_right_mps - s.wheel_measured.right_mps)});
    de12 = std::max({de12, std::abs(t.e1_m - s.control.error.e1_m), std::abs(t.e2_m - s.control.error.e2_m)});
    de3 = std::max(de3, std::abs(t.e3_rad - s.control.error.e3_rad));
    const bool last = k + 1 == run.samples.size();
    EXPECT_EQ(t.flags & link::telemetry_flag::kRunning, link::telemetry_flag::kRunning);
    EXPECT_EQ((t.flags & link::telemetry_flag::kFinished) != 0, last);
  }
  std::printf(
      "%s: telemetry vs core run_closed_loop (%zu samples): pose %.3g m, heading %.3g rad, reference %.3g, "
      "v %.3g m/s, omega %.3g rad/s, wheels %.3g m/s, e1 e2 %.3g m, e3 %.3g rad\n",
      c.name, run.samples.size(), dpos, dtheta, dref, dcmd_v, dcmd_w, dwheel, de12, de3);
  // Tolerance (docs/firmware.md): half a wire unit (the telemetry rounds to 1 mm, 1 mrad, 1 mm/s,
  // 1 mrad/s) plus what two encoder counts of odometry difference make (the single-precision control
  // path moves an encoder edge now and then): 17 um of position, 42 urad of heading (2 counts / L),
  // 0.17 mm/s of wheel speed (2 counts / Ts), and through the gains (k2 = 3) 0.1 mm/s, 0.1 mrad/s.
  const double counts2 = 2 * mpc;
  EXPECT_LE(dpos, 0.0005 + counts2);
  EXPECT_LE(dtheta, 0.0005 + counts2 / 0.4);
  EXPECT_LE(dref, 0.0005 + 1e-6);  // the reference only passes through float
  EXPECT_LE(dcmd_v, 0.0005 + 1e-4);
  EXPECT_LE(dcmd_w, 0.0005 + 1e-4);
  EXPECT_LE(dwheel, 0.0005 + counts2 / 0.1);
  EXPECT_LE(de12, 0.0005 + counts2);
  EXPECT_LE(de3, 0.0005 + counts2 / 0.4);
  EXPECT_EQ(states(station),
            (std::vector<link::RobotState>{link::RobotState::kLoaded, link::RobotState::kRunning,
                                           link::RobotState::kFinished}));
}

INSTANTIATE_TEST_SUITE_P(
    Paper, MatchesCore,
    ::testing::Values(MatchCase{"square_fixed", paper_square, false, 0.0, 3},
                      MatchCase{"arcs_scheduled", paper_arcs, true, 0.0, 1},
                      MatchCase{"square_fixed_constant_slip", paper_square, false, 0.04, 2},
                      MatchCase{"square_nonlinear", paper_square, false, 0.0, 4, "nonlinear"},
                      MatchCase{"arcs_kanayama", paper_arcs, false, 0.0, 5, "kanayama"},
                      MatchCase{"arcs_periodic", paper_arcs, false, 0.0, 6, "periodic"},
                      MatchCase{"square_pure_pursuit", paper_square, false, 0.0, 7, "pure-pursuit"}),
    [](const auto& i) { return std::string(i.param.name); });

TEST(RobotApp, ControllerIdsAreAcceptedWithTheirOwnGainRules) {
  host::HostSystem system(config());
  Station station(system);
  station.run_ms(50);
  for (const char* law : {"nonlinear", "kanayama", "periodic", "pure-pursuit"}) {
    const link::ParameterValues v = wire_parameters(law, false);
    station.send(link::SetParameters{v});
    station.run_ms(100);
    ASSERT_FALSE(station.parameters.empty());
    EXPECT_EQ(station.parameters.back().msg.values, v) << law;
  }
  EXPECT_TRUE(station.statuses.empty());
  const link::ParameterValues accepted = station.parameters.back().msg.values;
  link::ParameterValues bad[3] = {wire_parameters("kanayama", false), wire_parameters("pure-pursuit", false),
                                  wire_parameters("periodic", false)};
  bad[0].gain_mode = link::GainMode::kScheduled;  // only linear and nonlinear have a scheduled mode
  bad[1].gain_c = 1.0f;                           // pure-pursuit's gain_c is reserved (0)
  bad[2].gain_c = 0.0f;                           // ks must be > 0
  for (const link::ParameterValues& v : bad) {
    station.send(link::SetParameters{v});
    station.run_ms(100);
    EXPECT_EQ(station.parameters.back().msg.values, accepted);  // unchanged
    ASSERT_FALSE(station.statuses.empty());
    EXPECT_EQ(station.statuses.back().msg.faults, link::fault::kInvalidParameters);
  }
}

TEST(RobotApp, HeartbeatLossMidRunRampsTheWheelsToRest) {
  host::HostSystem system(config());
  Station station(system);
  const auto samples = wire_samples(paper_square());
  load_and_start(station, samples);
  station.run_ms(5000);
  ASSERT_EQ(station.last_state(), link::RobotState::kRunning);
  const double speed =
      std::max(std::abs(system.wheel_speeds().left_mps), std::abs(system.wheel_speeds().right_mps));
  ASSERT_GT(speed, 0.05);

  station.heartbeats = false;
  const std::uint32_t lost_at = system.now_ms();
  // The timeout (0.5 s), then the ramp at the 1 m/s^2 limit from at most the wheels' speed, then the
  // wheel speed loop settles (rise time 0.1 s).
  const std::uint32_t allowed_ms = 500 + static_cast<std::uint32_t>(speed / 1.0 * 1000.0) + 200;
  auto at_rest = [&] {
    return std::abs(system.wheel_speeds().left_mps) < 1e-3 &&
           std::abs(system.wheel_speeds().right_mps) < 1e-3;
  };
  ASSERT_TRUE(station.run_until(at_rest, 5000));
  const std::uint32_t rest_after = system.now_ms() - lost_at;
  std::printf("heartbeat lost at %u ms: wheels at rest after %u ms (allowed %u ms)\n", lost_at, rest_after,
              allowed_ms);
  EXPECT_LE(rest_after, allowed_ms);
  EXPECT_GE(rest_after, 500u - 100u);  // the last heartbeat left up to 100 ms before
  ASSERT_FALSE(station.statuses.empty());
  EXPECT_EQ(station.statuses.back().msg.state, link::RobotState::kAborted);
  EXPECT_EQ(station.statuses.back().msg.faults, link::fault::kHeartbeatTimeout);
  // The abort came after the timeout, not before.
  EXPECT_GE(station.statuses.back().at_ms - lost_at, 500u - 100u);
  EXPECT_LE(station.statuses.back().at_ms - lost_at, 500u + 2 * 10u + 10u);
  // Telemetry during the ramp carries the failsafe flag; it ends with the wheels measured at rest.
  station.run_ms(500);
  ASSERT_FALSE(station.telemetry.empty());
  const link::TelemetrySample& last = station.telemetry.back();
  EXPECT_TRUE(last.flags & link::telemetry_flag::kFailsafe);
  EXPECT_FALSE(last.flags & link::telemetry_flag::kRunning);
  EXPECT_LE(std::abs(last.wheel_left_mps), 0.001f);  // below 1 mm/s before rounding
  EXPECT_LE(std::abs(last.wheel_right_mps), 0.001f);
  // The ramp's last sample, and only it, says the wheels are at rest.
  EXPECT_TRUE(last.flags & link::telemetry_flag::kAtRest);
  std::size_t at_rest_samples = 0;
  for (const auto& t : station.telemetry)
    at_rest_samples += (t.flags & link::telemetry_flag::kAtRest) ? 1 : 0;
  EXPECT_EQ(at_rest_samples, 1u);
  // The ramp stayed within the acceleration limit: no wheel command faster than 1 m/s^2 down.
  for (std::size_t i = 1; i < station.telemetry.size(); ++i) {
    const auto& a = station.telemetry[i - 1];
    const auto& b = station.telemetry[i];
    if (!(b.flags & link::telemetry_flag::kFailsafe) || !(a.flags & link::telemetry_flag::kFailsafe))
      continue;
    EXPECT_LE(std::abs(b.v_cmd_mps - a.v_cmd_mps), 1.0 * 0.1 + 0.002);
  }
}

TEST(RobotApp, EmergencyStopActsAtTheNextControlSample) {
  host::HostSystem system(config());
  Station station(system);
  const auto samples = wire_samples(paper_square());
  load_and_start(station, samples);
  station.run_ms(3050);
  const std::size_t before = station.telemetry.size();
  const std::uint32_t last_t = station.telemetry.back().t_ms;
  station.send(link::EmergencyStop{});
  ASSERT_TRUE(station.run_until([&] { return station.last_state() == link::RobotState::kAborted; }, 1000));
  EXPECT_EQ(station.statuses.back().msg.faults, link::fault::kEmergencyStop);
  station.run_ms(50);  // radio latency of the telemetry
  // Samples until the stop arrived (serial + radio latency, < one Ts) ran the law; the sample at
  // which it acted carries the flag and a zero command.
  std::optional<link::TelemetrySample> stop_sample;
  for (std::size_t i = before; i < station.telemetry.size(); ++i) {
    if (station.telemetry[i].flags & link::telemetry_flag::kEmergencyStop) {
      stop_sample = station.telemetry[i];
      break;
    }
  }
  ASSERT_TRUE(stop_sample.has_value());
  EXPECT_LE(stop_sample->t_ms, last_t + 200u);  // the next sample after the stop reached the robot
  EXPECT_EQ(stop_sample->v_cmd_mps, 0.0f);
  EXPECT_EQ(stop_sample->omega_cmd_radps, 0.0f);
  // The motor driver's own ramp (1 m/s^2) from 0.1 m/s, then the speed loop: at rest within 0.4 s.
  station.run_ms(400);
  EXPECT_LT(std::abs(system.wheel_speeds().left_mps), 1e-3);
  EXPECT_LT(std::abs(system.wheel_speeds().right_mps), 1e-3);
  // The ramp ended with one sample flagged at rest (e-stop flag kept); no stop telemetry after it.
  station.run_ms(300);
  ASSERT_FALSE(station.telemetry.empty());
  const link::TelemetrySample& last = station.telemetry.back();
  EXPECT_EQ(last.flags, link::telemetry_flag::kEmergencyStop | link::telemetry_flag::kAtRest);
  const std::size_t count = station.telemetry.size();
  station.run_ms(500);
  EXPECT_EQ(station.telemetry.size(), count);
}

TEST(RobotApp, StopAbortsAndEveryTransitionIsReported) {
  host::HostSystem system(config());
  Station station(system);
  const auto samples = wire_samples(paper_square());
  load_and_start(station, samples);
  station.run_ms(1000);
  station.send(link::Stop{});
  station.run_ms(1000);
  // Restart the held trajectory after the abort, then a new upload empties the store.
  const std::uint32_t hash = link::trajectory_hash(100, samples);
  station.send(start_for(hash));
  station.run_ms(500);
  station.send(link::Stop{});
  station.run_ms(1500);
  std::vector<link::TrajectorySampleWire> shorter(samples.begin(), samples.begin() + 20);
  ASSERT_TRUE(station.upload(shorter, 100, 2));
  station.send(start_for(link::trajectory_hash(100, shorter)));
  ASSERT_TRUE(station.run_until([&] { return station.last_state() == link::RobotState::kFinished; }, 5000));
  using S = link::RobotState;
  EXPECT_EQ(states(station), (std::vector<S>{S::kLoaded, S::kRunning, S::kAborted, S::kRunning, S::kAborted,
                                             S::kIdle, S::kLoaded, S::kRunning, S::kFinished}));
  for (const auto& s : station.statuses) EXPECT_EQ(s.msg.faults, 0) << static_cast<int>(s.msg.state);
}

// Defect A: an UploadBegin repeated after verification (its UploadResult lost) unloaded the robot.
TEST(RobotApp, ARepeatedUploadBeginAfterVerificationKeepsTheTrajectoryLoaded) {
  host::HostSystem system(config());
  Station station(system);
  const auto samples = wire_samples(paper_square());
  ASSERT_TRUE(station.upload(samples, 100, 9));
  station.run_ms(50);
  ASSERT_EQ(station.last_state(), link::RobotState::kLoaded);
  const std::uint32_t hash = link::trajectory_hash(100, samples);
  const std::size_t results = station.upload_results.size();
  const std::size_t statuses = station.statuses.size();
  station.send(link::UploadBegin{9, static_cast<std::uint16_t>(samples.size()), 100, hash});
  station.run_ms(100);
  // Answered as before (the same UploadResult ok), no transition.
  ASSERT_EQ(station.upload_results.size(), results + 1);
  EXPECT_EQ(station.upload_results.back().msg.outcome, link::UploadOutcome::kOk);
  EXPECT_EQ(station.upload_results.back().msg.hash, hash);
  EXPECT_EQ(station.statuses.size(), statuses);
  EXPECT_EQ(system.robot_state(), link::RobotState::kLoaded);
  // And the verified hash starts the run.
  station.send(start_for(hash));
  EXPECT_TRUE(station.run_until([&] { return station.last_state() == link::RobotState::kRunning; }, 200));
  EXPECT_EQ(station.statuses.back().msg.faults, 0);
}

// Defect B: GetParameters, Stop and EmergencyStop were handled without decoding, so a payload of the
// wrong length was answered. Every message's payload is now decoded, and a wrong length is dropped and
// counted.
TEST(RobotApp, APayloadOfTheWrongLengthIsDroppedAndCountedForEveryMessage) {
  host::HostSystem system(config());
  Station station(system);
  station.run_ms(50);
  const std::array<std::uint8_t, 32> zeros{};
  struct Case {
    link::MessageType type;
    std::size_t size;
  };
  const Case cases[] = {
      {link::MessageType::kGetParameters, 1},  {link::MessageType::kGetParameters, 5},
      {link::MessageType::kStop, 1},           {link::MessageType::kEmergencyStop, 1},
      {link::MessageType::kHello, 8},          {link::MessageType::kHeartbeat, 6},
      {link::MessageType::kSetParameters, 19}, {link::MessageType::kSetParameters, 21},
      {link::MessageType::kStart, 15},         {link::MessageType::kUploadBegin, 3},
      {link::MessageType::kUploadChunk, 10},   {link::MessageType::kGetStatus, 1},
      {link::MessageType::kHello, 14},  // the layout before the boot id
  };
  std::uint64_t malformed = system.counters().robot_frames_malformed;
  for (const Case& c : cases) {
    const std::size_t hellos = station.hellos.size(), params = station.parameters.size(),
                      statuses = station.statuses.size(), results = station.upload_results.size();
    station.send_raw(c.type, std::span<const std::uint8_t>(zeros).first(c.size));
    station.run_ms(50);
    const auto what = ::testing::Message() << "type 0x" << std::hex << static_cast<int>(c.type) << std::dec
                                           << ", " << c.size << " bytes";
    EXPECT_EQ(station.hellos.size(), hellos) << what;
    EXPECT_EQ(station.parameters.size(), params) << what;
    EXPECT_EQ(station.statuses.size(), statuses) << what;
    EXPECT_EQ(station.upload_results.size(), results) << what;
    EXPECT_EQ(system.counters().robot_frames_malformed, malformed + 1) << what;
    malformed = system.counters().robot_frames_malformed;
  }
  EXPECT_EQ(system.robot_state(), link::RobotState::kIdle);
  // The right length is answered.
  station.send(link::GetParameters{});
  station.run_ms(50);
  EXPECT_EQ(station.parameters.size(), 1u);
}

/// A random source with a fixed stream (splitmix64 of a seed), counting its draws; `zeros` draws of 0
/// first, or failing every time.
class ScriptedRandom final : public hal::RandomSource {
 public:
  explicit ScriptedRandom(std::uint64_t seed, int zeros = 0, bool fail = false)
      : stream_(seed), zeros_(zeros), fail_(fail) {}
  bool fill(std::span<std::uint8_t> out) override {
    ++draws;
    if (fail_) return false;
    if (zeros_ > 0) {
      --zeros_;
      std::fill(out.begin(), out.end(), std::uint8_t{0});
      return true;
    }
    return stream_.fill(out);
  }
  int draws = 0;

 private:
  hal::SeededRandom stream_;
  int zeros_;
  bool fail_;
};

std::uint32_t first_u32_of(std::uint64_t seed) {
  hal::SeededRandom r(seed);
  return hal::draw_nonzero_u32(r);
}

TEST(RobotApp, EveryHelloCarriesTheBootIdDrawnOnceFromItsRandomSource) {
  ScriptedRandom random(0x1234);
  host::HostSystemConfig c = config();
  c.random = &random;
  host::HostSystem system(c);
  ASSERT_NE(first_u32_of(0x1234), 0u);
  EXPECT_EQ(system.robot().boot_id(), first_u32_of(0x1234));
  EXPECT_EQ(random.draws, 1);
  Station station(system, kRobot, 0x5EED0001u, false);
  station.run_ms(100);
  ASSERT_TRUE(station.greet());
  station.send(link::Hello{}, kRobot);  // a probe (station id 0)
  station.run_ms(100);
  std::size_t robot_hellos = 0;
  for (const auto& h : station.hellos) {
    if (h.source != kRobot) {
      EXPECT_EQ(h.msg.boot_id, 0u);  // the bridge has none
      continue;
    }
    ++robot_hellos;
    EXPECT_EQ(h.msg.boot_id, first_u32_of(0x1234));
  }
  EXPECT_EQ(robot_hellos, 3u);  // boot Hello, answer, probe answer
  EXPECT_EQ(random.draws, 1);   // drawn once
}

TEST(RobotApp, TwoRobotsWithDifferentSourcesHaveDifferentBootIdsAndAZeroDrawIsRedrawn) {
  ScriptedRandom a(1), b(2), zero_first(1, 2), broken(1, 0, true);
  host::HostSystemConfig c = config();
  c.random = &a;
  host::HostSystem first(c);
  c.random = &b;
  host::HostSystem second(c);
  EXPECT_NE(first.robot().boot_id(), second.robot().boot_id());
  EXPECT_NE(first.robot().boot_id(), 0u);
  EXPECT_NE(second.robot().boot_id(), 0u);
  c.random = &zero_first;
  host::HostSystem redrawn(c);
  EXPECT_EQ(zero_first.draws, 3);  // 0, 0, then the stream's first word
  EXPECT_EQ(redrawn.robot().boot_id(), first.robot().boot_id());
  c.random = &broken;
  host::HostSystem fallback(c);
  EXPECT_EQ(fallback.robot().boot_id(), robot::kFallbackBootId);
  // Without a source of its own, the host system's getrandom(2): two systems differ (a chance of
  // 2^-32 that they do not).
  host::HostSystem r1(config()), r2(config());
  EXPECT_NE(r1.robot().boot_id(), r2.robot().boot_id());
}

TEST(RobotApp, ARestartedRobotSaysHelloWithANewBootIdAndOwnsNobody) {
  ScriptedRandom random(7);
  host::HostSystemConfig c = config();
  c.random = &random;
  host::HostSystem system(c);
  Station station(system);
  ASSERT_EQ(system.robot().owner_address(), link::address::kSessionFirst);
  const std::uint32_t first = system.robot().boot_id();
  const std::size_t hellos = station.hellos.size();
  system.restart_robot();
  EXPECT_NE(system.robot().boot_id(), first);  // the next draw of the same source
  EXPECT_EQ(random.draws, 2);
  EXPECT_FALSE(system.robot().owner_address().has_value());
  station.run_ms(100);
  ASSERT_EQ(station.hellos.size(), hellos + 1);  // its boot Hello
  EXPECT_EQ(station.hellos.back().source, kRobot);
  EXPECT_EQ(station.hellos.back().msg.station_id, 0u);
  EXPECT_EQ(station.hellos.back().msg.boot_id, system.robot().boot_id());
}

TEST(HostRandom, GetrandomFillsEveryByte) {
  host::HostRandom random;
  // 4096 bytes: each byte value 0..255 is expected 16 times; a byte left unwritten (0 from the
  // start) or a short read would show as one value far too often.
  std::vector<std::uint8_t> bytes(4096, 0);
  ASSERT_TRUE(random.fill(bytes));
  std::array<int, 256> counts{};
  for (const std::uint8_t b : bytes) ++counts[b];
  EXPECT_LT(*std::max_element(counts.begin(), counts.end()), 48);
  std::vector<std::uint8_t> again(4096, 0);
  ASSERT_TRUE(random.fill(again));
  EXPECT_NE(bytes, again);
  EXPECT_TRUE(random.fill(std::span<std::uint8_t>()));  // nothing asked: nothing to do
}

TEST(RobotApp, GetStatusFromTheOwnerIsAnsweredWithStatusFromAnotherStationRefused) {
  host::HostSystem system(config());
  Station owner(system);
  owner.run_ms(50);
  ASSERT_TRUE(owner.statuses.empty());
  owner.send(link::GetStatus{});
  owner.run_ms(50);
  ASSERT_EQ(owner.statuses.size(), 1u);
  EXPECT_EQ(owner.statuses.back().msg.state, link::RobotState::kIdle);
  EXPECT_EQ(owner.statuses.back().msg.faults, 0);

  // While running, GetStatus says so.
  const auto samples = wire_samples(paper_square());
  load_and_start(owner, samples);
  owner.run_ms(500);
  owner.send(link::GetStatus{});
  owner.run_ms(50);
  EXPECT_EQ(owner.statuses.back().msg.state, link::RobotState::kRunning);

  // From another source: nothing, counted as refused.
  const std::uint32_t refused = system.robot().counters().frames_refused;
  const std::size_t statuses = owner.statuses.size();
  owner.send_raw(link::MessageType::kGetStatus, {}, 0x05);
  owner.send_raw(link::MessageType::kGetStatus, {}, link::address::kStation);
  owner.run_ms(100);
  EXPECT_EQ(owner.statuses.size(), statuses);
  EXPECT_EQ(system.robot().counters().frames_refused, refused + 2);
}

// Defect C: the robot checked no source address, so a second station on the channel was answered,
// could Stop a run and kept its failsafe from tripping.
TEST(RobotApp, ASecondStationCannotTakeCommandOrKeepAliveAnOwnedRobotButItsEmergencyStopWorks) {
  host::HostSystem system(config());
  Station owner(system);
  ASSERT_EQ(owner.source(), link::address::kSessionFirst);
  Station other(system, kRobot, 0x0BADF00Du, false);
  // Both stations share one serial line here: each keeps what is meant for it by its id.
  other.heartbeats = false;
  EXPECT_FALSE(other.greet());
  EXPECT_TRUE(other.refused());
  EXPECT_EQ(system.robot().counters().hellos_refused, 1u);

  const auto samples = wire_samples(paper_square());
  load_and_start(owner, samples);
  // A Stop from another source (0x05, and the unassigned 0x00) is refused, counted, not answered.
  const std::uint32_t refused = system.robot().counters().frames_refused;
  owner.send_raw(link::MessageType::kStop, {}, 0x05);
  owner.send_raw(link::MessageType::kStop, {}, link::address::kStation);
  owner.run_ms(300);
  EXPECT_EQ(system.robot_state(), link::RobotState::kRunning);
  EXPECT_EQ(system.robot().counters().frames_refused, refused + 2);

  // The owner goes silent; heartbeats from 0x05 do not keep the run alive: the failsafe trips.
  owner.heartbeats = false;
  const std::uint32_t silent_at = system.now_ms();
  const std::array<std::uint8_t, 5> hb{};
  for (int i = 0; i < 10; ++i) {
    owner.send_raw(link::MessageType::kHeartbeat, hb, 0x05);
    owner.run_ms(100);
  }
  ASSERT_EQ(system.robot_state(), link::RobotState::kAborted);
  EXPECT_EQ(owner.statuses.back().msg.faults, link::fault::kHeartbeatTimeout);
  EXPECT_LT(owner.statuses.back().at_ms - silent_at, 700u);
  // At rest after the failsafe, the silent owner's robot is free: the other station takes it, and
  // the held trajectory (not its own) is dropped.
  ASSERT_TRUE(owner.run_until([&] { return !system.robot().owner_address().has_value(); }, 3000));
  EXPECT_TRUE(other.greet());
  EXPECT_EQ(other.source(), link::address::kSessionFirst + 1);
  other.run_ms(50);
  EXPECT_EQ(system.robot_state(), link::RobotState::kIdle);
  other.send(start_for(link::trajectory_hash(100, samples)));
  other.run_ms(100);
  EXPECT_EQ(other.statuses.back().msg.faults, link::fault::kTrajectoryHash);
}

TEST(RobotApp, AnEmergencyStopFromAnyStationStopsTheRun) {
  host::HostSystem system(config());
  Station owner(system);
  const auto samples = wire_samples(paper_square());
  load_and_start(owner, samples);
  owner.run_ms(500);
  owner.send_raw(link::MessageType::kEmergencyStop, {}, 0x07);
  ASSERT_TRUE(owner.run_until([&] { return owner.last_state() == link::RobotState::kAborted; }, 300));
  EXPECT_EQ(owner.statuses.back().msg.faults, link::fault::kEmergencyStop);
}

TEST(RobotApp, AnEmergencyStopFromAnotherStationIsConfirmedToItAndToTheOwner) {
  host::HostSystem system(config());
  Station owner(system);
  const auto samples = wire_samples(paper_square());
  load_and_start(owner, samples);
  owner.run_ms(500);
  // The station that saw the danger does not own the robot: without its own Status it could not tell
  // whether the robot stopped (it drops what is addressed to the owner).
  const auto& log = owner.addressed_statuses;
  std::size_t before = log.size();
  owner.send_raw(link::MessageType::kEmergencyStop, {}, 0x07);
  ASSERT_TRUE(owner.run_until([&] { return owner.last_state() == link::RobotState::kAborted; }, 300));
  owner.run_ms(50);
  ASSERT_EQ(log.size(), before + 2);
  const link::Status aborted{link::RobotState::kAborted, link::fault::kEmergencyStop};
  EXPECT_EQ(log[before], std::make_pair(owner.source(), aborted));
  EXPECT_EQ(log[before + 1], std::make_pair(std::uint8_t{0x07}, aborted));
  // Not running (aborted, at rest): a second one is answered at once, to both again.
  owner.run_ms(3000);
  before = log.size();
  owner.send_raw(link::MessageType::kEmergencyStop, {}, 0x07);
  owner.run_ms(50);
  ASSERT_EQ(log.size(), before + 2);
  EXPECT_EQ(log[before], std::make_pair(owner.source(), aborted));
  EXPECT_EQ(log[before + 1], std::make_pair(std::uint8_t{0x07}, aborted));
  // The owner's own EmergencyStop is answered once, to it.
  owner.send(link::EmergencyStop{});
  owner.run_ms(50);
  ASSERT_EQ(log.size(), before + 3);
  EXPECT_EQ(log[before + 2], std::make_pair(owner.source(), aborted));
}

TEST(RobotApp, AStartRunWithANonFinitePoseIsRefusedAsInvalid) {
  host::HostSystem system(config());
  Station station(system);
  const auto samples = wire_samples(paper_square());
  ASSERT_TRUE(station.upload(samples, 100, 1));
  station.run_ms(50);
  ASSERT_EQ(system.robot_state(), link::RobotState::kLoaded);
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    // The 16 bytes of a StartRun for the held hash, with a non-finite x (the decoder refuses it).
    std::array<std::uint8_t, 16> payload{};
    link::WireWriter w(payload);
    w.u32(link::trajectory_hash(100, samples));
    w.f32(bad);
    w.f32(-0.5f);
    w.f32(0.0f);
    const std::size_t statuses = station.statuses.size();
    const std::uint64_t malformed = system.counters().robot_frames_malformed;
    station.send_raw(link::MessageType::kStart, payload);
    station.run_ms(50);
    ASSERT_EQ(station.statuses.size(), statuses + 1);
    EXPECT_EQ(station.statuses.back().msg.state, link::RobotState::kLoaded);
    EXPECT_EQ(station.statuses.back().msg.faults, link::fault::kInvalidParameters);
    EXPECT_EQ(system.counters().robot_frames_malformed, malformed + 1);
  }
  EXPECT_EQ(system.robot_state(), link::RobotState::kLoaded);
}

TEST(RobotApp, TheOwnerReleaseTimeIsConfigurable) {
  host::HostSystemConfig c = config();
  c.owner_release_ms = 20000;  // robot-sim's at --speed 6.67: 3 s of wall time
  host::HostSystem system(c);
  Station owner(system);
  owner.heartbeats = false;
  owner.run_ms(firmware::robot::kOwnerReleaseMs + 500);
  EXPECT_TRUE(system.robot().owner_address().has_value());  // the built-in 3 s would have freed it
  const std::uint32_t t0 = system.now_ms();
  ASSERT_TRUE(owner.run_until([&] { return !system.robot().owner_address().has_value(); }, 20000));
  EXPECT_LE(system.now_ms() - t0 + firmware::robot::kOwnerReleaseMs + 500, 20000u + 10u);
}

TEST(RobotApp, AnOwnersSilenceFreesAnIdleRobotAfterTheReleaseTime) {
  host::HostSystem system(config());
  Station owner(system);
  owner.heartbeats = false;
  const std::uint32_t t0 = system.now_ms();
  ASSERT_TRUE(owner.run_until([&] { return !system.robot().owner_address().has_value(); }, 5000));
  // Counted from the robot's hearing of the Hello, the line and radio time before t0.
  EXPECT_GE(system.now_ms() - t0, firmware::robot::kOwnerReleaseMs - 50);
  EXPECT_LE(system.now_ms() - t0, firmware::robot::kOwnerReleaseMs + 10);
  // A restarted station (a new id) gets its robot back.
  Station restarted(system, kRobot, 0x5EED0002u);
  EXPECT_EQ(restarted.source(), link::address::kSessionFirst + 1);
  // The owner greeting again keeps its address.
  EXPECT_TRUE(restarted.greet());
  EXPECT_EQ(restarted.source(), link::address::kSessionFirst + 1);
}

TEST(RobotApp, MotorDriverFaultStopsTheRobotInTheFaultState) {
  host::HostSystemConfig c = config();
  c.motor_fault_at_ms = 4000;
  host::HostSystem system(c);
  Station station(system);
  const auto samples = wire_samples(paper_square());
  const std::uint32_t hash = load_and_start(station, samples);
  ASSERT_LT(system.now_ms(), 4000u);
  ASSERT_TRUE(station.run_until([&] { return station.last_state() == link::RobotState::kFault; }, 5000));
  EXPECT_EQ(station.statuses.back().msg.faults, link::fault::kMotorDriver);
  EXPECT_GE(station.statuses.back().at_ms, 4000u);
  // Latched: StartRun is refused, the state stays.
  station.send(start_for(hash));
  station.run_ms(200);
  EXPECT_EQ(station.last_state(), link::RobotState::kFault);
  EXPECT_EQ(station.statuses.back().msg.faults, link::fault::kMotorDriver);
}

TEST(RobotApp, UploadCompletesOverARadioWith5PercentLoss) {
  host::HostSystemConfig c = config(11);
  c.radio.frame_loss = 0.05;
  host::HostSystem system(c);
  Station station(system);
  const auto samples = wire_samples(paper_square());
  const std::uint32_t t0 = system.now_ms();
  ASSERT_TRUE(station.upload(samples, 100, 3));
  std::printf("upload of %zu samples over 5%% loss: %u ms, %u chunks sent, %u retransmissions\n",
              samples.size(), system.now_ms() - t0, station.last_upload_stats.chunks_sent,
              station.last_upload_stats.retransmissions);
  EXPECT_GT(station.last_upload_stats.retransmissions, 0u);
  EXPECT_GT(system.counters().radio_to_robot_lost, 0u);
  station.run_ms(100);
  ASSERT_FALSE(station.statuses.empty());
  EXPECT_EQ(station.last_state(), link::RobotState::kLoaded);
  // And it runs: started with the verified hash.
  station.send(start_for(link::trajectory_hash(100, samples)));
  EXPECT_TRUE(station.run_until([&] { return station.last_state() == link::RobotState::kRunning; }, 2000));
}

TEST(RobotApp, CorruptedRadioFramesAreRejectedByTheRobot) {
  host::HostSystemConfig c = config(5);
  c.radio.byte_corruption = 0.01;
  host::HostSystem system(c);
  Station station(system);
  const auto samples = wire_samples(paper_square());
  ASSERT_TRUE(station.upload(samples, 100, 4));
  station.run_ms(100);
  EXPECT_GT(system.counters().robot_frames_rejected, 0u);
  EXPECT_GT(station.counters().crc_errors, 0u);  // corrupted robot frames, caught end to end
  // The Status of the transition to loaded may itself have been corrupted: ask until one arrives.
  for (int i = 0; i < 20 && station.last_state() != link::RobotState::kLoaded; ++i) {
    station.send(link::GetStatus{});
    station.run_ms(100);
  }
  EXPECT_EQ(station.last_state(), link::RobotState::kLoaded);
}

}  // namespace
}  // namespace ts::firmware
