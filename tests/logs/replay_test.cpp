// Replay (logs::ReplayTransport, logs::ReplayPlayer): a simulate log and a run log written in this
// process as `simulate --log` and `run --simulated --log` write them, replayed through
// link::station::Session, compared with the logged telemetry channel. Time moves only by explicit
// calls (use_timer = false). The replay command is tested with the CLI (replay_cli_test.cpp).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QTemporaryDir>

#include <QCoreApplication>

#include "trackstation/core/controller.hpp"
#include "trackstation/core/plant.hpp"
#include "trackstation/core/robot_profile.hpp"
#include "trackstation/core/runner.hpp"
#include "trackstation/formats/profile_file.hpp"
#include "trackstation/formats/trajectory_file.hpp"
#include "trackstation/link/station/run_procedure.hpp"
#include "trackstation/logs/log_reader.hpp"
#include "trackstation/logs/replay.hpp"
#include "trackstation/logs/run_log.hpp"
#include "trackstation/station/connection.hpp"
#include "trackstation/station/run.hpp"
#include "trackstation/test_support/test_support.hpp"

namespace {

using ts::logs::FrameSource;
using ts::logs::LogContents;
using ts::logs::ReplayPlayer;
using ts::logs::ReplayPlayerConfig;
using ts::logs::TelemetryRecord;

/// The paper square (Section V) as `simulate` and `run` load it.
ts::formats::TrajectoryFile paper_square_file() {
  return ts::formats::load_trajectory_file(TS_RESOURCES_DIR "/trajectories/paper_square.json");
}

/// What `simulate --plant robot --seed 3 --log PATH` writes: the closed-loop run on core's robot
/// plant, with the paper's gains, and its header.
void write_simulate_log(const QString& path) {
  const ts::formats::TrajectoryFile file = paper_square_file();
  const ts::core::Trajectory& trajectory = file.trajectory;
  const ts::core::RobotProfile profile;
  const ts::core::Pose initial = trajectory.robot_initial.value_or(trajectory.samples.front().pose());
  ts::core::RobotPlant plant(profile, 3);
  ts::core::LinearTrackingController controller{ts::core::FixedGains{}};
  const ts::core::RunResult result =
      ts::core::run_closed_loop(trajectory, controller, plant, initial, profile.geometry);
  ts::logs::LogHeader h;
  h.source = "simulate";
  h.time_base = "simulated";
  h.transport = "robot plant";
  h.profile_json = ts::formats::profile_to_json(profile);
  ts::logs::set_law(h, "linear", ts::core::FixedGains{}, ts::core::ControllerParameters{});
  h.trajectory_name = file.name;
  h.sample_time_s = trajectory.sample_time_s;
  h.trajectory = ts::logs::trajectory_points(trajectory);
  h.trajectory_hash = ts::logs::trajectory_hash_text(trajectory);
  h.seed = 3;
  h.initial_x_m = initial.x_m;
  h.initial_y_m = initial.y_m;
  h.initial_theta_rad = initial.theta_rad;
  ts::logs::write_simulation_log(path, h, result);
}

/// What `run --simulated --seed 2 --log PATH` writes: the paper square over the link to the
/// in-process robot (the firmware on the host HAL), as fast as possible, through the composition root.
void write_run_log(const QString& path) {
  if (QCoreApplication::instance() == nullptr) {
    static int argc = 1;
    static char name[] = "ts_logs_replay_tests";
    static char* argv[] = {name, nullptr};
    new QCoreApplication(argc, argv);  // the transport's and the session's timers; lives to the end
  }
  ts::station::ConnectionSpec spec;
  spec.kind = ts::station::ConnectionSpec::Kind::kSimulated;
  spec.simulated.speed = 0;
  spec.simulated.seed = 2;
  QString error;
  const auto connection = ts::station::Connection::make(spec, &error);
  ASSERT_TRUE(connection) << error.toStdString();
  const ts::formats::TrajectoryFile file = paper_square_file();
  ts::station::RunRequest request;
  request.trajectory = file.trajectory;
  request.name = QString::fromStdString(file.name);
  ts::station::RunOptions options;
  options.log_path = path;
  const auto run = ts::station::Run::make(*connection, request, options, &error);
  ASSERT_TRUE(run) << error.toStdString();
  std::optional<bool> ok;
  QObject::connect(&run->procedure(), &ts::link::station::RunProcedure::done,
                   [&](bool o, const QString&) { ok = o; });
  ASSERT_TRUE(run->procedure().begin());
  ASSERT_TRUE(ts::test_support::wait_until([&] { return ok.has_value(); }, 120000));
  ASSERT_TRUE(*ok);
  ASSERT_TRUE(run->close_log(true, &error)) << error.toStdString();
}

QByteArray read_all(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

/// One simulate log and one run --simulated log for the whole suite.
class Replay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new QTemporaryDir();
    write_simulate_log(sim_log());
    write_run_log(run_log());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static QString sim_log() { return dir_->filePath("sim.mcap"); }
  static QString run_log() { return dir_->filePath("run.mcap"); }
  static QString path(const char* name) { return dir_->filePath(name); }

  static QTemporaryDir* dir_;
};
QTemporaryDir* Replay::dir_ = nullptr;

ReplayPlayerConfig manual() {
  ReplayPlayerConfig c;
  c.use_timer = false;
  return c;
}

/// Every record the player emits (cleared on reset, as a consumer must).
struct Collector {
  std::vector<TelemetryRecord> records;
  int resets = 0, finished = 0;
  std::vector<std::string> events;
  explicit Collector(ReplayPlayer& p) {
    QObject::connect(
        &p, &ReplayPlayer::telemetry,
        [this](const ts::link::TelemetrySample&, const TelemetryRecord& r) { records.push_back(r); });
    QObject::connect(&p, &ReplayPlayer::reset, [this] {
      ++resets;
      records.clear();
      events.clear();
    });
    QObject::connect(&p, &ReplayPlayer::finished, [this] { ++finished; });
    QObject::connect(&p, &ReplayPlayer::event_reached,
                     [this](const ts::logs::EventRecord& e) { events.push_back(e.kind); });
  }
};

bool same(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

void expect_same_records(const std::vector<TelemetryRecord>& a, const std::vector<TelemetryRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].log_time_ns, b[i].log_time_ns) << i;
    for (const ts::logs::TelemetryField& f : ts::logs::kTelemetryFields)
      ASSERT_TRUE(same(a[i].*f.member, b[i].*f.member)) << "sample " << i << " " << f.name;
  }
}

TEST_F(Replay, SimulateLogDecodesToTheLoggedTelemetryAtWireResolution) {
  const LogContents logged = ts::logs::read_log(sim_log());
  ReplayPlayer player(manual());
  player.open(sim_log());
  EXPECT_EQ(player.frame_source(), FrameSource::kSynthesized);  // simulate logs no raw frames
  EXPECT_EQ(player.frame_count(), 2 * logged.telemetry.size());
  EXPECT_DOUBLE_EQ(player.duration_s(), 80.0);
  Collector c(player);
  player.run_to_end();
  EXPECT_EQ(c.finished, 1);
  EXPECT_FALSE(player.playing());
  ASSERT_EQ(c.records.size(), logged.telemetry.size());
  EXPECT_EQ(player.session()->stats().rx.crc_errors, 0U);
  EXPECT_GT(player.writes_dropped(), 0U);  // its Hellos: accepted, dropped
  for (std::size_t i = 0; i < c.records.size(); ++i) {
    const TelemetryRecord& got = c.records[i];
    const TelemetryRecord& want = logged.telemetry[i];
    EXPECT_EQ(got.log_time_ns, want.log_time_ns) << i;
    EXPECT_NEAR(got.t, want.t, 0.5e-3) << i;  // t_ms
    // The reference comes from the header's trajectory: exact.
    EXPECT_EQ(got.x_ref, want.x_ref) << i;
    EXPECT_EQ(got.theta_ref, want.theta_ref) << i;
    EXPECT_EQ(got.v_ref, want.v_ref) << i;
    // Wire units: 1 mm, 1 mrad, 1 mm/s, 1 mrad/s (rounded: half a unit), headings in [-pi, pi].
    const double mm = 0.5e-3 + 1e-6;
    EXPECT_NEAR(got.x, want.x, mm) << i;
    EXPECT_NEAR(got.y, want.y, mm) << i;
    EXPECT_NEAR(std::remainder(got.theta - want.theta, 2 * std::numbers::pi), 0.0, mm) << i;
    EXPECT_NEAR(got.v, want.v, mm) << i;
    EXPECT_NEAR(got.omega, want.omega, mm) << i;
    EXPECT_NEAR(got.e1, want.e1, mm) << i;
    EXPECT_NEAR(got.e2, want.e2, mm) << i;
    EXPECT_NEAR(std::remainder(got.e3 - want.e3, 2 * std::numbers::pi), 0.0, mm) << i;
    EXPECT_NEAR(got.wheel_left_meas, want.wheel_left_meas, mm) << i;
    EXPECT_NEAR(got.wheel_right_meas, want.wheel_right_meas, mm) << i;
    ASSERT_TRUE(got.flags);
    EXPECT_EQ((*got.flags >> 1) & 1u, want.saturated.value_or(false) ? 1u : 0u) << i;
  }
  EXPECT_EQ(c.events, (std::vector<std::string>{"start", "finished"}));
}

TEST_F(Replay, RunLogDecodesExactlyTheLoggedTelemetry) {
  const LogContents logged = ts::logs::read_log(run_log());
  ReplayPlayer player(manual());
  player.open(run_log());
  EXPECT_EQ(player.frame_source(), FrameSource::kRecorded);
  EXPECT_EQ(player.frame_count(), logged.raw_frames.size());
  Collector c(player);
  player.run_to_end();
  // The live Session decoded these very frames into the logged telemetry: same values, bit for bit.
  ASSERT_EQ(c.records.size(), logged.telemetry.size());
  for (std::size_t i = 0; i < c.records.size(); ++i) {
    for (const ts::logs::TelemetryField& f : ts::logs::kTelemetryFields)
      ASSERT_TRUE(same(c.records[i].*f.member, logged.telemetry[i].*f.member))
          << "sample " << i << " " << f.name;
    EXPECT_EQ(c.records[i].flags, logged.telemetry[i].flags) << i;
    // Replayed at its frame's logged time; live, the Session (connected first) decoded the frame
    // before SessionLogger stamped it, so the frame's time is the later one.
    EXPECT_GE(c.records[i].log_time_ns, logged.telemetry[i].log_time_ns) << i;
    if (i > 0) {
      EXPECT_GE(c.records[i].log_time_ns, c.records[i - 1].log_time_ns) << i;
    }
  }
  // The robot's Hello was recorded: the link came up as it did live.
  EXPECT_EQ(player.session()->link_state(), ts::link::station::LinkState::kUp);
  ASSERT_TRUE(player.session()->stats().robot.hello);
  EXPECT_EQ(player.session()->stats().rx.good_frames, logged.raw_frames.size());
  EXPECT_EQ(c.events.size(), logged.events.size());
}

TEST_F(Replay, SeekForwardAndBackwardGiveTheSameSamplesAsStraightPlay) {
  ReplayPlayer straight(manual());
  straight.open(sim_log());
  Collector all(straight);
  straight.run_to_end();

  ReplayPlayer p(manual());
  p.open(sim_log());
  Collector c(p);
  p.seek(40.0);
  EXPECT_DOUBLE_EQ(p.position_s(), 40.0);
  expect_same_records(c.records, {all.records.begin(), all.records.begin() + 401});  // t = 0 .. 40 s
  p.seek(12.34);  // backwards: reset, decoded again from the start
  EXPECT_EQ(c.resets, 1);
  expect_same_records(c.records, {all.records.begin(), all.records.begin() + 124});
  p.seek(55.0);
  p.seek(1000.0);  // clamped to the end
  EXPECT_DOUBLE_EQ(p.position_s(), p.duration_s());
  EXPECT_EQ(c.finished, 1);
  expect_same_records(c.records, all.records);
  EXPECT_EQ(c.events, all.events);
}

TEST_F(Replay, PlayAdvancesByWallTimeTimesSpeed) {
  ReplayPlayer p(manual());
  p.open(sim_log());
  Collector c(p);
  p.advance(1000);  // paused: nothing moves
  EXPECT_EQ(p.position_s(), 0.0);
  EXPECT_TRUE(c.records.empty());
  p.play();
  ASSERT_TRUE(p.set_speed(2.0));
  p.advance(1000);
  EXPECT_DOUBLE_EQ(p.position_s(), 2.0);
  EXPECT_EQ(c.records.size(), 21U);  // t = 0, 0.1, ..., 2.0
  ASSERT_TRUE(p.set_speed(0.1));
  for (int i = 0; i < 10; ++i) p.advance(100);  // 1 s of wall clock at 0.1x
  EXPECT_NEAR(p.position_s(), 2.1, 1e-9);
  EXPECT_EQ(c.records.size(), 22U);
  p.pause();
  p.advance(5000);
  EXPECT_NEAR(p.position_s(), 2.1, 1e-9);
  p.set_fast(true);
  p.play();
  while (p.playing()) p.advance(0);  // as fast as possible: frames per turn, whatever the wall time
  EXPECT_EQ(c.finished, 1);
  EXPECT_EQ(c.records.size(), 801U);
}

TEST_F(Replay, SpeedOutsideTenthToTenIsRefused) {
  ReplayPlayer p(manual());
  for (double bad : {0.0, 0.09, 10.01, -1.0, 100.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_FALSE(p.set_speed(bad)) << bad;
    EXPECT_EQ(p.speed(), 1.0);
  }
  EXPECT_TRUE(p.set_speed(0.1));
  EXPECT_TRUE(p.set_speed(10.0));
  EXPECT_EQ(p.speed(), 10.0);
}

TEST_F(Replay, StepAdvancesExactlyOneSampleAndPauses) {
  ReplayPlayer straight(manual());
  straight.open(run_log());
  Collector all(straight);
  straight.run_to_end();

  ReplayPlayer p(manual());
  p.open(run_log());
  Collector c(p);
  p.play();
  for (std::size_t k = 0; k < 5; ++k) {
    ASSERT_TRUE(p.step());
    EXPECT_FALSE(p.playing());
    ASSERT_EQ(c.records.size(), k + 1);
    EXPECT_EQ(c.records.back().t, all.records[k].t);
    EXPECT_EQ(static_cast<std::uint64_t>(std::llround(p.position_s() * 1e9)), all.records[k].log_time_ns);
  }
  p.seek(p.duration_s());
  EXPECT_FALSE(p.step());  // nothing left
  expect_same_records(c.records, all.records);
}

TEST_F(Replay, ACutLogReplaysWhatItHoldsAndBadFilesAreRefused) {
  const QByteArray bytes = read_all(run_log());
  const QString cut = path("cut.mcap");
  {
    QFile f(cut);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(bytes.left(bytes.size() * 2 / 3 + 5));
  }
  ReplayPlayer p(manual());
  p.open(cut);
  ASSERT_FALSE(p.warnings().empty());
  EXPECT_NE(p.warnings().front().find("at byte"), std::string::npos) << p.warnings().front();
  Collector c(p);
  p.run_to_end();
  EXPECT_GT(c.records.size(), 100U);
  EXPECT_LT(c.records.size(), 801U);

  const QString text = path("not.mcap");
  {
    QFile f(text);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write("hello\n");
  }
  EXPECT_THROW(p.open(text), ts::logs::LogError);
  EXPECT_THROW(p.open(path("missing.mcap")), ts::logs::LogError);
}

}  // namespace
