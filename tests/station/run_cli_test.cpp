// `trackstation run` as a user runs it (QProcess): exit codes with one line on stderr, and the
// telemetry CSV against `trackstation simulate --plant robot` over the in-process robot and over
// trackstation-robot-sim's pty.
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmath>

#include <gtest/gtest.h>
#include <QDeadlineTimer>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QTemporaryDir>
#include <QThread>

#include <array>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "trackstation/link/auth.hpp"
#include "trackstation/link/frame.hpp"
#include "trackstation/test_support/test_support.hpp"

namespace {

using ts::test_support::paper_square;
using Result = ts::test_support::ProcessResult;

Result run(const QString& exe, const QStringList& args, int timeout_ms = 120000) {
  return ts::test_support::run_process(exe, args, timeout_ms);
}

Result trackstation(const QStringList& args, int timeout_ms = 120000) {
  return run(TS_TRACKSTATION_EXE, args, timeout_ms);
}

QStringList lines_of(const QString& text) {
  return text.split('\n', Qt::SkipEmptyParts);
}

/// Rows of a CSV file as name -> column of numbers.
std::map<QString, std::vector<double>> read_csv(const QString& path) {
  QFile f(path);
  std::map<QString, std::vector<double>> cols;
  if (!f.open(QIODevice::ReadOnly)) return cols;
  const QStringList lines = lines_of(QString::fromUtf8(f.readAll()));
  if (lines.isEmpty()) return cols;
  const QStringList header = lines.front().split(',');
  for (qsizetype i = 1; i < lines.size(); ++i) {
    const QStringList v = lines[i].split(',');
    for (qsizetype c = 0; c < header.size() && c < v.size(); ++c) cols[header[c]].push_back(v[c].toDouble());
  }
  return cols;
}

/// Every column of the run's first 14 (but the reference ones, which are the trajectory's) equals
/// simulate's to the telemetry's wire resolution: half of 1 mm, 1 mrad, 1 mm/s, 1 mrad/s.
void expect_matches_simulate(const QString& run_csv, const QString& simulate_csv) {
  const auto a = read_csv(run_csv);
  const auto b = read_csv(simulate_csv);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.at("t").size(), b.at("t").size());
  for (const char* col : {"t", "x_ref", "y_ref", "theta_ref", "v_ref", "omega_ref"}) {
    for (std::size_t i = 0; i < a.at(col).size(); ++i)
      ASSERT_NEAR(a.at(col)[i], b.at(col)[i], 1e-12) << col << " row " << i;
  }
  for (const char* col : {"x", "y", "theta", "v", "omega", "e1", "e2", "e3"}) {
    double worst = 0;
    for (std::size_t i = 0; i < a.at(col).size(); ++i)
      worst = std::max(worst, std::abs(a.at(col)[i] - b.at(col)[i]));
    EXPECT_LE(worst, 0.5e-3 + 2e-5) << col;  // + float rounding of the SI conversion
  }
}

TEST(RunCli, NoDeviceExits4WithOneLine) {
  const Result r =
      trackstation({"run", "--port", "/nonexistent/ttyTS", "--trajectory", paper_square(), "--quiet"});
  EXPECT_EQ(r.code, 4);
  ASSERT_EQ(lines_of(r.err).size(), 1) << r.err.toStdString();
  EXPECT_EQ(r.err.trimmed().toStdString(),
            "trackstation run: cannot open the device: /nonexistent/ttyTS: no such device");
}

TEST(RunCli, UsageErrorsExit2) {
  Result r = trackstation({"run", "--trajectory", paper_square()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.trimmed().toStdString(),
            "trackstation run: give exactly one of --port DEVICE and --simulated");
  r = trackstation({"run", "--port", "/dev/null"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.trimmed().toStdString(), "trackstation run: missing --trajectory FILE");
  r = trackstation({"run", "--port", "/dev/null", "--trajectory", "/nonexistent.json"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines_of(r.err).size(), 1);
  r = trackstation({"run", "--port", "/dev/null", "--trajectory", paper_square(), "--ts", "0.0005"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.err.contains("--ts")) << r.err.toStdString();
  r = trackstation({"run", "--port", "/dev/null", "--trajectory", paper_square(), "--heartbeat-hz", "1"});
  EXPECT_EQ(r.code, 2);
  r = trackstation({"help", "run"});
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(r.out.contains("--trajectory"));
}

TEST(RunCli, SilentDeviceExits4NoHandshake) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  const QString slave = QString::fromLocal8Bit(ptsname(master));
  const Result r = trackstation({"run", "--port", slave, "--trajectory", paper_square(), "--quiet"});
  ::close(master);
  EXPECT_EQ(r.code, 4);
  ASSERT_EQ(lines_of(r.err).size(), 1) << r.err.toStdString();
  EXPECT_TRUE(r.err.startsWith("trackstation run: no handshake: no Hello from robot 0 within 3 s"))
      << r.err.toStdString();
}

TEST(RunCli, SimulatedPaperSquareEqualsSimulateToTheWireResolution) {
  QTemporaryDir dir;
  const QString run_csv = dir.filePath("run.csv"), sim_csv = dir.filePath("sim.csv");
  const Result r = trackstation({"run", "--simulated", "--trajectory", paper_square(), "--csv", run_csv});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_TRUE(r.out.contains("Telemetry: 801 of 801 samples")) << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("robot finished the trajectory"));
  const Result s =
      trackstation({"simulate", paper_square(), "--plant", "robot", "--csv", sim_csv, "--quiet"});
  ASSERT_EQ(s.code, 0) << s.err.toStdString();
  expect_matches_simulate(run_csv, sim_csv);
  QFile f(run_csv);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  EXPECT_TRUE(
      f.readLine().startsWith("t,x_ref,y_ref,theta_ref,v_ref,omega_ref,x,y,theta,v,omega,e1,e2,e3,"
                              "wheel_left_meas,wheel_right_meas,flags"));
}

TEST(RunCli, ControllerTheFirmwareDoesNotRunIsRefused) {
  Result r =
      trackstation({"run", "--port", "/dev/null", "--trajectory", paper_square(), "--controller", "mpc"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(
      r.err.trimmed().toStdString(),
      "trackstation run: --controller mpc: the robot firmware does not run this law (docs/controllers.md); "
      "try it with simulate or compare");
  r = trackstation({"run", "--port", "/dev/null", "--trajectory", paper_square(), "--controller", "periodic",
                    "--gains", "fixed:1,2,3"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.err.contains("--gains: applies to the linear and nonlinear laws")) << r.err.toStdString();
}

TEST(RunCli, SimulatedRunWithEachFirmwareLawEqualsSimulate) {
  // The controller id travels in SetParameters; the firmware's law (float) equals core's (double)
  // to the wire resolution.
  for (const char* law : {"nonlinear", "kanayama", "periodic", "pure-pursuit"}) {
    QTemporaryDir dir;
    const QString run_csv = dir.filePath("run.csv"), sim_csv = dir.filePath("sim.csv");
    const Result r = trackstation(
        {"run", "--simulated", "--trajectory", paper_square(), "--controller", law, "--csv", run_csv});
    ASSERT_EQ(r.code, 0) << law << ": " << r.err.toStdString();
    EXPECT_TRUE(r.out.contains(law)) << r.out.toStdString();
    const Result s = trackstation(
        {"simulate", paper_square(), "--plant", "robot", "--controller", law, "--csv", sim_csv, "--quiet"});
    ASSERT_EQ(s.code, 0) << s.err.toStdString();
    expect_matches_simulate(run_csv, sim_csv);
  }
}

TEST(RunCli, PaperSquareOverTheRobotSimulatorsPtyAtSpeed20) {
  QTemporaryDir dir;
  const QString link = dir.filePath("robot-link");
  QProcess sim;
  // A failsafe of 3 s of wall clock (60 s simulated at 20 x; the run is 80 s) keeps the test about the
  // link: the default 0.5 s was seen to trip on a machine running two test processes and a build at
  // once (RunCli.PaperSquareOverTheRobotSimulatorAtDefaults runs the defaults).
  sim.start(TS_ROBOT_SIM_EXE,
            {"--link", link, "--speed", "20", "--initial", "0,-0.5,0", "--failsafe-ms", "3000"});
  ASSERT_TRUE(sim.waitForStarted());
  QDeadlineTimer deadline(10000);
  while (!QFileInfo::exists(link) && !deadline.hasExpired()) QThread::msleep(20);
  ASSERT_TRUE(QFileInfo::exists(link));
  const QString run_csv = dir.filePath("run.csv"), sim_csv = dir.filePath("sim.csv");
  const Result r = trackstation(
      {"run", "--port", link, "--trajectory", paper_square(), "--heartbeat-hz", "100", "--csv", run_csv});
  sim.terminate();
  if (!sim.waitForFinished(5000)) sim.kill();
  ASSERT_EQ(r.code, 0) << r.err.toStdString() << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("Telemetry: 801 of 801 samples")) << r.out.toStdString();
  const Result s =
      trackstation({"simulate", paper_square(), "--plant", "robot", "--csv", sim_csv, "--quiet"});
  ASSERT_EQ(s.code, 0);
  expect_matches_simulate(run_csv, sim_csv);
}

// Regression (issue 13): both programs at their defaults, the simulator at 20 x. The station
// heartbeats at 5 Hz of wall clock; the robot's failsafe was 0.5 s of simulated time (25 ms of wall
// clock) and aborted the run 0.2 s in with "robot aborted (faults: heartbeat timeout)". The
// simulator keeps the failsafe at 0.5 s of wall clock.
TEST(RunCli, PaperSquareOverTheRobotSimulatorAtDefaults) {
  QTemporaryDir dir;
  const QString link = dir.filePath("robot-link");
  QProcess sim;
  sim.start(TS_ROBOT_SIM_EXE, {"--link", link, "--speed", "20"});
  ASSERT_TRUE(sim.waitForStarted());
  QDeadlineTimer deadline(10000);
  while (!QFileInfo::exists(link) && !deadline.hasExpired()) QThread::msleep(20);
  ASSERT_TRUE(QFileInfo::exists(link));
  const Result r = trackstation({"run", "--port", link, "--trajectory", paper_square()});
  sim.terminate();
  if (!sim.waitForFinished(5000)) sim.kill();
  ASSERT_EQ(r.code, 0) << r.err.toStdString() << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("robot finished the trajectory")) << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("Telemetry: 801 of 801 samples")) << r.out.toStdString();
}

/// trackstation-robot-sim with its pty at `link` and a failsafe of `failsafe_ms` of wall clock,
/// unplugged 10 simulated seconds into the run for `away_s` simulated seconds (counted from the
/// robot's start of the run, so a slow station start-up, e.g. under ASan, cannot move the unplug into
/// the upload).
Result run_with_unplug(const QString& link, const QString& failsafe_ms, const QString& away_s) {
  QProcess sim;
  sim.start(TS_ROBOT_SIM_EXE, {"--link", link, "--speed", "20", "--initial", "0,-0.5,0", "--failsafe-ms",
                               failsafe_ms, "--unplug-in-run", "10", "--replug-after", away_s});
  if (!sim.waitForStarted()) return {};
  QDeadlineTimer deadline(10000);
  while (!QFileInfo::exists(link) && !deadline.hasExpired()) QThread::msleep(20);
  const Result r =
      trackstation({"run", "--port", link, "--trajectory", paper_square(), "--heartbeat-hz", "100"});
  sim.terminate();
  if (!sim.waitForFinished(5000)) sim.kill();
  return r;
}

TEST(RunCli, UnplugAndReplugShorterThanTheFailsafeIsRiddenThrough) {
  QTemporaryDir dir;
  // Failsafe 1 s of wall clock (20 s simulated at 20 x): longer than the pty's absence and the
  // station's 200 ms reconnect poll (4 s simulated).
  const Result r = run_with_unplug(dir.filePath("robot-link"), "1000", "1");
  ASSERT_EQ(r.code, 0) << r.err.toStdString() << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("link lost: ")) << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("reconnected; robot state running")) << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("robot finished the trajectory"));
  EXPECT_TRUE(r.out.contains("link lost 1 time(s), reconnected 1"));
}

TEST(RunCli, UnplugLongerThanTheFailsafeFailsTruthfully) {
  QTemporaryDir dir;
  // Away 20 s simulated (1 s of wall clock) > failsafe 250 ms of wall clock (5 s simulated).
  const Result r = run_with_unplug(dir.filePath("robot-link"), "250", "20");
  EXPECT_EQ(r.code, 4) << r.out.toStdString();
  ASSERT_EQ(lines_of(r.err).size(), 1) << r.err.toStdString();
  // The robot's own Status, or the station's inference from its silence; never "running".
  EXPECT_TRUE(r.err.startsWith("trackstation run: robot aborted (faults: heartbeat timeout)") ||
              r.err.startsWith("trackstation run: the robot is not running"))
      << r.err.toStdString();
  EXPECT_TRUE(r.out.contains("reconnected; robot state aborted") ||
              r.out.contains("reconnected; robot state unknown"))
      << r.out.toStdString();
  EXPECT_FALSE(r.out.contains("reconnected; robot state running"));
}

// ---------------------------------------------------------------------------------------------
// `trackstation key provision` against a scripted robot on a pty (its USB serial port).

/// Writes a key file (mode 0600) of `key`; returns its path.
QString write_key_file(const QTemporaryDir& dir, const QString& name, const ts::link::LinkKey& key) {
  std::array<char, ts::link::kKeyFileSize> text{};
  EXPECT_TRUE(ts::link::format_key_file(key, text));
  const QString path = dir.filePath(name);
  QFile f(path);
  EXPECT_TRUE(f.open(QIODevice::WriteOnly));
  f.write(text.data(), static_cast<qsizetype>(text.size()));
  f.close();
  f.setPermissions(QFileDevice::ReadOwner | QFileDevice::WriteOwner);
  return path;
}

ts::link::LinkKey key_of(std::uint8_t seed) {
  ts::link::LinkKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(seed + 13 * i);
  return key;
}

/// Runs `trackstation args` while a scripted robot on `pty` answers each ProvisionKey with
/// answer(key received) (nullopt: silence). `received` gets the keys it was sent.
Result provision(
    ts::test_support::Pty& pty, const QStringList& args,
    const std::function<std::optional<ts::link::ProvisionResult>(const ts::link::LinkKey&)>& answer,
    std::vector<ts::link::LinkKey>* received) {
  QProcess p;
  p.start(TS_TRACKSTATION_EXE, args);
  Result r;
  if (!p.waitForStarted()) return r;
  ts::link::Deframer deframer;
  std::uint8_t sequence = 0;
  QDeadlineTimer deadline(60000);
  while (!p.waitForFinished(10) && !deadline.hasExpired()) {
    const QByteArray in = pty.read_available();
    deframer.feed(
        std::span(reinterpret_cast<const std::uint8_t*>(in.constData()), static_cast<std::size_t>(in.size())),
        [&](const ts::link::FrameView& f) {
          const auto msg = ts::link::decode_message<ts::link::ProvisionKey>(f);
          if (!msg || f.keyed) return;
          received->push_back(msg->key);
          const auto result = answer(msg->key);
          if (!result) return;
          std::array<std::uint8_t, ts::link::kMaxWireFrameSize> out{};
          const auto n = ts::link::encode_message(*result, ts::link::address::robot(0), f.header.source,
                                                  sequence++, out);
          if (n) pty.write(QByteArray(reinterpret_cast<const char*>(out.data()), static_cast<qsizetype>(*n)));
        });
  }
  if (p.state() != QProcess::NotRunning) {
    p.kill();
    p.waitForFinished();
    return r;
  }
  r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
  r.out = QString::fromUtf8(p.readAllStandardOutput());
  r.err = QString::fromUtf8(p.readAllStandardError());
  return r;
}

std::string check_text(const ts::link::LinkKey& key) {
  char text[16];
  std::snprintf(text, sizeof text, "%08x", static_cast<unsigned>(ts::link::KeySchedule(key).check_value()));
  return text;
}

TEST(KeyProvisionCli, TheKeyIsSentOnTheSerialPortAndTheStoredCheckValueIsChecked) {
  QTemporaryDir dir;
  ts::test_support::Pty pty;
  ASSERT_TRUE(pty.ok());
  const ts::link::LinkKey key = key_of(3);
  const QString file = write_key_file(dir, "robot.key", key);
  const std::uint32_t check = ts::link::KeySchedule(key).check_value();
  std::vector<ts::link::LinkKey> received;
  Result r = provision(
      pty, {"key", "provision", "--port", pty.slave, file},
      [&](const ts::link::LinkKey& k) {
        return ts::link::ProvisionResult{ts::link::ProvisionOutcome::kStored,
                                         ts::link::KeySchedule(k).check_value()};
      },
      &received);
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  ASSERT_FALSE(received.empty());
  EXPECT_EQ(received.front(), key);
  EXPECT_EQ(r.out.toStdString(), "robot provisioned: key check " + check_text(key) + " stored (" +
                                     pty.slave.toStdString() + ")\n");

  // The robot stored another key (its check value says so): refused.
  received.clear();
  r = provision(
      pty, {"key", "provision", "--port", pty.slave, file},
      [&](const ts::link::LinkKey&) {
        return ts::link::ProvisionResult{ts::link::ProvisionOutcome::kStored, check ^ 1u};
      },
      &received);
  EXPECT_EQ(r.code, 4);
  EXPECT_TRUE(
      r.err.contains(QStringLiteral("not this file's %1").arg(QString::fromStdString(check_text(key)))))
      << r.err.toStdString();

  // Busy, storage failed, no answer: each said plainly, exit 4.
  r = provision(
      pty, {"key", "provision", "--port", pty.slave, file},
      [&](const ts::link::LinkKey&) {
        return ts::link::ProvisionResult{ts::link::ProvisionOutcome::kBusy, 0};
      },
      &received);
  EXPECT_EQ(r.code, 4);
  EXPECT_EQ(r.err.toStdString(),
            "trackstation key: the robot is busy running a trajectory (stop it, then provision again)\n");
  r = provision(
      pty, {"key", "provision", "--port", pty.slave, file},
      [&](const ts::link::LinkKey&) {
        return ts::link::ProvisionResult{ts::link::ProvisionOutcome::kStorageFailed, 0};
      },
      &received);
  EXPECT_EQ(r.code, 4);
  EXPECT_TRUE(r.err.contains("could not store the key")) << r.err.toStdString();
  received.clear();
  r = provision(
      pty, {"key", "provision", "--port", pty.slave, "--timeout", "1.5", file},
      [&](const ts::link::LinkKey&) { return std::nullopt; }, &received);
  EXPECT_EQ(r.code, 4);
  EXPECT_TRUE(
      r.err.startsWith(QStringLiteral("trackstation key: no answer from %1 within 1.5 s").arg(pty.slave)))
      << r.err.toStdString();
  EXPECT_GE(received.size(), 2u);  // sent again every second
  // No such device.
  r = trackstation({"key", "provision", "--port", "/nonexistent/ttyTS", file});
  EXPECT_EQ(r.code, 4);
  EXPECT_EQ(r.err.toStdString(),
            "trackstation key: cannot open the device: /nonexistent/ttyTS: no such device\n");
}

// ---------------------------------------------------------------------------------------------
// The authenticated link end to end: `trackstation run` against `trackstation-robot-sim --key-file`.

/// `trackstation args` with XDG_DATA_HOME in `data_home` (no default key of the user's).
Result trackstation_in(const QString& data_home, const QStringList& args, int timeout_ms = 120000) {
  return ts::test_support::run_process(TS_TRACKSTATION_EXE, args, timeout_ms, {},
                                       {{"XDG_DATA_HOME", data_home}});
}

/// trackstation-robot-sim at 20 x with `extra` options, its pty at `link` once it is there.
bool start_sim(QProcess& sim, const QString& link, const QStringList& extra) {
  sim.start(TS_ROBOT_SIM_EXE, QStringList{"--link", link, "--speed", "20", "--failsafe-ms", "3000"} + extra);
  if (!sim.waitForStarted()) return false;
  QDeadlineTimer deadline(10000);
  while (!QFileInfo::exists(link) && !deadline.hasExpired()) QThread::msleep(20);
  return QFileInfo::exists(link);
}

void stop_sim(QProcess& sim) {
  sim.terminate();
  if (!sim.waitForFinished(5000)) sim.kill();
}

class KeyedRunCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(dir_.isValid());
    robot_key_ = dir_.filePath("robot.key");
    const Result r = trackstation_in(dir_.path(), {"key", "new", robot_key_});
    ASSERT_EQ(r.code, 0) << r.err.toStdString();
    check_ = r.out.trimmed().mid(QStringLiteral("key check ").size());
    ASSERT_EQ(check_.size(), 8) << r.out.toStdString();
  }
  QTemporaryDir dir_;
  QString robot_key_, check_;
};

TEST_F(KeyedRunCli, TheSameKeyRunsOnAnAuthenticatedLinkAndSaysSo) {
  QProcess sim;
  const QString link = dir_.filePath("robot-link");
  ASSERT_TRUE(start_sim(sim, link, {"--key-file", robot_key_}));
  const Result r = trackstation_in(dir_.path(), {"run", "--port", link, "--trajectory", paper_square(),
                                                 "--key-file", robot_key_, "--heartbeat-hz", "50"});
  stop_sim(sim);
  ASSERT_EQ(r.code, 0) << r.err.toStdString() << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("robot finished the trajectory")) << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("Telemetry: 801 of 801 samples")) << r.out.toStdString();
  EXPECT_TRUE(r.out.contains(QStringLiteral(", authenticated link (key check %1). ").arg(check_)))
      << r.out.toStdString();
}

TEST_F(KeyedRunCli, AnotherKeyIsRefusedByTheRobotAndNoKeyIsRefusedByTheStation) {
  const QString other = dir_.filePath("other.key");
  ASSERT_EQ(trackstation_in(dir_.path(), {"key", "new", other}).code, 0);
  QProcess sim;
  const QString link = dir_.filePath("robot-link");
  ASSERT_TRUE(start_sim(sim, link, {"--key-file", robot_key_}));
  QElapsedTimer wall;
  wall.start();
  Result r = trackstation_in(
      dir_.path(), {"run", "--port", link, "--trajectory", paper_square(), "--key-file", other, "--quiet"});
  const qint64 refused_ms = wall.elapsed();
  EXPECT_EQ(r.code, 4) << r.out.toStdString();
  ASSERT_EQ(lines_of(r.err).size(), 1) << r.err.toStdString();
  EXPECT_TRUE(r.err.startsWith("trackstation run: no handshake: the robot refused our key (key check "))
      << r.err.toStdString();
  EXPECT_FALSE(r.err.contains(check_));  // our key check is the other file's
  EXPECT_LT(refused_ms, 2500);           // at the refusal, not after the 3 s handshake timeout
  r = trackstation_in(dir_.path(), {"run", "--port", link, "--trajectory", paper_square(), "--quiet"});
  stop_sim(sim);
  EXPECT_EQ(r.code, 4) << r.out.toStdString();
  EXPECT_EQ(
      r.err.toStdString(),
      "trackstation run: no handshake: robot 0 requires an authenticated link; no key for it (--key-file)\n");
}

TEST_F(KeyedRunCli, AKeyForARobotWithoutOneIsADowngradeRefused) {
  QProcess sim;
  const QString link = dir_.filePath("robot-link");
  ASSERT_TRUE(start_sim(sim, link, {}));
  // Without a key first (the robot stays this station's for 3 s after); then with one, refused whether
  // the robot is still owned or free again.
  const Result plain = trackstation_in(dir_.path(), {"run", "--port", link, "--trajectory", paper_square()});
  const Result r = trackstation_in(dir_.path(), {"run", "--port", link, "--trajectory", paper_square(),
                                                 "--key-file", robot_key_, "--quiet"});
  stop_sim(sim);
  EXPECT_EQ(r.code, 4);
  EXPECT_EQ(r.err.toStdString(),
            "trackstation run: no handshake: robot 0 answered without authentication, but we hold its key: "
            "refusing (downgrade)\n");
  ASSERT_EQ(plain.code, 0) << plain.err.toStdString();
  EXPECT_TRUE(plain.out.contains(", unauthenticated link. ")) << plain.out.toStdString();
}

TEST_F(KeyedRunCli, AKeyProvisionedOnTheBenchPortIsTheOneTheRobotTakes) {
  // The robot starts without a key (its key file does not exist yet) and is given robot.key on its
  // bench port; then the keyed run is authenticated.
  QProcess sim;
  const QString link = dir_.filePath("robot-link"), bench = dir_.filePath("robot-bench");
  const QString storage = dir_.filePath("robot-storage.key");
  ASSERT_TRUE(start_sim(sim, link, {"--key-file", storage, "--provision-link", bench}));
  QDeadlineTimer deadline(10000);
  while (!QFileInfo::exists(bench) && !deadline.hasExpired()) QThread::msleep(20);
  const Result p = trackstation_in(dir_.path(), {"key", "provision", "--port", bench, robot_key_});
  ASSERT_EQ(p.code, 0) << p.err.toStdString();
  EXPECT_TRUE(p.out.contains(QStringLiteral("key check %1 stored").arg(check_))) << p.out.toStdString();
  const Result r = trackstation_in(dir_.path(), {"run", "--port", link, "--trajectory", paper_square(),
                                                 "--key-file", robot_key_, "--heartbeat-hz", "50"});
  stop_sim(sim);
  ASSERT_EQ(r.code, 0) << r.err.toStdString() << r.out.toStdString();
  EXPECT_TRUE(r.out.contains(QStringLiteral("authenticated link (key check %1)").arg(check_)))
      << r.out.toStdString();
}

}  // namespace
