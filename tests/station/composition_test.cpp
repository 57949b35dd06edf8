// The composition root: a connection choice becomes a transport and a session, a run request a plan,
// a run procedure and a run log, as `trackstation run` and the GUI use them.
#include <gtest/gtest.h>
#include <QFile>
#include <QTemporaryDir>

#include "trackstation/core/trajectory.hpp"
#include "trackstation/link/station/serial_transport.hpp"
#include "trackstation/logs/log_reader.hpp"
#include "trackstation/station/connection.hpp"
#include "trackstation/station/in_process_transport.hpp"
#include "trackstation/station/run.hpp"
#include "trackstation/test_support/test_support.hpp"

namespace ts::station {
namespace {

using test_support::wait_until;

/// A straight line at 0.1 m/s for 3 s, sampled at 0.1 s.
RunRequest straight_request() {
  RunRequest r;
  core::SegmentPath path;
  path.segments.push_back(core::Straight{0.1, 3.0});
  r.trajectory = core::sample_segments(path, 0.1);
  r.name = QStringLiteral("straight");
  r.gains = core::FixedGains{0.8, 3.0, 0.8};
  return r;
}

ConnectionSpec simulated_as_fast_as_possible() {
  ConnectionSpec spec;
  spec.kind = ConnectionSpec::Kind::kSimulated;
  spec.simulated.speed = 0;
  spec.simulated.seed = 7;
  return spec;
}

TEST(Composition, TheConnectionChoiceMakesTheTransportAndTheSession) {
  ConnectionSpec sim = simulated_as_fast_as_possible();
  sim.robot_id = 3;
  sim.heartbeat_hz = 10;
  QString error;
  const auto c = Connection::make(sim, &error);
  ASSERT_TRUE(c) << error.toStdString();
  ASSERT_TRUE(c->simulated());
  EXPECT_EQ(c->transport().description().kind, "in-process");
  EXPECT_EQ(c->session().config().robot_id, 3);
  EXPECT_EQ(c->session().config().heartbeat_hz, 10.0);
  EXPECT_EQ(c->seed(), 7u);
  EXPECT_EQ(sim.text(), "simulated robot (in-process)");

  ConnectionSpec serial;
  serial.kind = ConnectionSpec::Kind::kSerial;
  EXPECT_FALSE(Connection::make(serial, &error));
  EXPECT_EQ(error, "no serial port chosen");
  serial.port = QStringLiteral("/dev/ttyTS-missing");
  const auto s = Connection::make(serial, &error);
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->simulated());
  EXPECT_FALSE(s->seed());
  EXPECT_EQ(s->transport().description().kind, "serial");
  EXPECT_FALSE(s->session().start());  // no such device
  EXPECT_EQ(serial.text(), "/dev/ttyTS-missing at 115200 baud");
}

TEST(Composition, ThePlanCarriesTheLawOnTheWireAndRefusesWhatTheRobotCannotRun) {
  RunRequest r = straight_request();
  QString error;
  auto plan = plan_run(r, &error);
  ASSERT_TRUE(plan) << error.toStdString();
  EXPECT_EQ(plan->samples.size(), r.trajectory.samples.size());
  EXPECT_EQ(plan->sample_time_ms, 100);
  EXPECT_EQ(plan->parameters.controller, link::ControllerId::kLinear);
  EXPECT_FLOAT_EQ(plan->parameters.gain_b, 3.0f);

  r.controller = "kanayama";
  r.controller_parameters = {{"kx", 0.5}};
  plan = plan_run(r, &error);
  ASSERT_TRUE(plan) << error.toStdString();
  EXPECT_EQ(plan->parameters.controller, link::ControllerId::kKanayama);
  EXPECT_FLOAT_EQ(plan->parameters.gain_a, 0.5f);

  r.controller = "mpc";
  r.controller_parameters.clear();
  EXPECT_FALSE(plan_run(r, &error));
  EXPECT_EQ(error, "the robot firmware does not run mpc");

  r = straight_request();
  r.trajectory.samples.clear();
  EXPECT_FALSE(plan_run(r, &error));
  EXPECT_EQ(error, "straight: the trajectory has no samples");
}

TEST(Composition, ARunOnTheSimulatedRobotFinishesAndItsLogIsKept) {
  QTemporaryDir dir;
  QString error;
  const auto c = Connection::make(simulated_as_fast_as_possible(), &error);
  ASSERT_TRUE(c);
  RunOptions options;
  options.log_path = dir.filePath("straight.mcap");
  const auto run = Run::make(*c, straight_request(), options, &error);
  ASSERT_TRUE(run) << error.toStdString();
  EXPECT_EQ(run->log_path(), options.log_path);
  std::optional<bool> ok;
  QString reason;
  QObject::connect(&run->procedure(), &link::station::RunProcedure::done, [&](bool o, const QString& why) {
    ok = o;
    reason = why;
  });
  ASSERT_TRUE(run->procedure().begin());
  ASSERT_TRUE(wait_until([&] { return ok.has_value(); }));
  EXPECT_TRUE(*ok) << reason.toStdString();
  EXPECT_NEAR(c->simulated()->system()->true_pose().x_m, 0.3, 0.05);
  ASSERT_TRUE(run->close_log(true, &error)) << error.toStdString();
  EXPECT_TRUE(run->log_path().isEmpty());
  const logs::LogContents log = logs::read_log(options.log_path);
  ASSERT_TRUE(log.header);
  EXPECT_EQ(log.header->source, "run");
  EXPECT_EQ(log.header->trajectory_name, "straight");
  EXPECT_EQ(log.header->transport, c->transport().description().text().toStdString());
  EXPECT_EQ(log.header->seed, 7u);
  EXPECT_EQ(log.telemetry.size(), 31u);

  // A log is never written over, and a run whose log is not kept leaves no file.
  EXPECT_FALSE(Run::make(*c, straight_request(), options, &error));
  EXPECT_TRUE(error.contains("straight.mcap")) << error.toStdString();
  options.log_path = dir.filePath("dropped.mcap");
  const auto dropped = Run::make(*c, straight_request(), options, &error);
  ASSERT_TRUE(dropped);
  ASSERT_TRUE(dropped->close_log(false, &error));
  EXPECT_FALSE(QFile::exists(options.log_path));
}

TEST(Composition, TheStartPoseIsTheRequestsElseTheTrajectorysElseItsFirstPose) {
  RunRequest r = straight_request();
  EXPECT_EQ(r.initial_pose().x_m, r.trajectory.samples.front().x_m);
  r.trajectory.robot_initial = core::Pose{0.0, -0.5, 0.0};
  EXPECT_EQ(r.initial_pose().y_m, -0.5);
  r.initial = core::Pose{1.0, 2.0, 0.5};
  EXPECT_EQ(r.initial_pose().x_m, 1.0);
  const logs::LogHeader h = run_log_header(r, QStringLiteral("fake"), std::nullopt);
  EXPECT_EQ(h.initial_x_m, 1.0);
  EXPECT_FALSE(h.seed);
  EXPECT_EQ(h.controller, "linear");
}

}  // namespace
}  // namespace ts::station
