// The trackstation CLI contract (docs/cli.md), tested on the real executable.
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <QDataStream>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRect>
#include <QSettings>
#include <QTemporaryDir>

#include <sys/stat.h>

#include "trackstation/link/auth.hpp"
#include "trackstation/test_support/test_support.hpp"

namespace {

using ts::test_support::paper_square;
using Result = ts::test_support::ProcessResult;

Result run(const QStringList& args, const QString& working_dir = {}) {
  return ts::test_support::run_process(QStringLiteral(TS_TRACKSTATION_EXE), args, 120000, working_dir);
}
QString resource(const QString& relative) {
  return ts::test_support::resource_path(relative);
}

QByteArray read_all(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return f.readAll();
}

void write_text(const QString& path, const QByteArray& text) {
  QFile f(path);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly)) << path.toStdString();
  f.write(text);
}

/// A small valid trajectory of our own (one straight and one arc).
QByteArray small_trajectory_json() {
  return R"({
  "format": "trackstation.trajectory",
  "version": 1,
  "name": "small",
  "sample_time_s": 0.1,
  "reference_start": { "x_m": 0, "y_m": 0, "theta_rad": 0 },
  "path": { "type": "segments", "segments": [
    { "type": "straight", "v_mps": 0.2, "duration_s": 5 },
    { "type": "arc", "v_mps": 0.2, "omega_radps": 0.4, "duration_s": 5 } ] }
})";
}

const char* const kHeader =
    "t,x_ref,y_ref,theta_ref,v_ref,omega_ref,x,y,theta,v,omega,e1,e2,e3,"
    "v_meas,omega_meas,wheel_left_cmd,wheel_right_cmd,wheel_left_meas,wheel_right_meas,"
    "x_true,y_true,theta_true,k1,k2,k3,saturated";

std::vector<QStringList> csv_rows(const QString& path, QString* header) {
  const QStringList lines = QString::fromUtf8(read_all(path)).split('\n', Qt::SkipEmptyParts);
  std::vector<QStringList> rows;
  for (qsizetype i = 0; i < lines.size(); ++i) {
    if (i == 0) {
      *header = lines[i];
      continue;
    }
    rows.push_back(lines[i].split(','));
  }
  return rows;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(tmp_.isValid());
    ASSERT_TRUE(QFileInfo(QStringLiteral(TS_TRACKSTATION_EXE)).isExecutable());
  }
  QString path(const QString& name) const { return QDir(tmp_.path()).filePath(name); }
  /// Every output an exit-2 run could have written.
  QStringList outputs() const {
    return {"--csv", path("o.csv"), "--metrics", path("m.json"), "--plots", path("plots")};
  }
  void expect_nothing_written() const {
    EXPECT_FALSE(QFileInfo::exists(path("o.csv")));
    EXPECT_FALSE(QFileInfo::exists(path("m.json")));
    EXPECT_FALSE(QFileInfo::exists(path("plots")));
  }
  /// Exit 2, exactly one line on stderr containing `needle`, nothing written.
  void expect_usage_error(const QStringList& args, const QString& needle) const {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << r.err.toStdString();
    EXPECT_EQ(r.err.count('\n'), 1) << r.err.toStdString();
    EXPECT_TRUE(r.err.endsWith('\n'));
    EXPECT_TRUE(r.err.contains(needle))
        << "stderr: " << r.err.toStdString() << "\nexpected: " << needle.toStdString();
    expect_nothing_written();
  }
  QTemporaryDir tmp_;
};

// ---------------------------------------------------------------------------------------------

TEST_F(Cli, HelpAndVersion) {
  Result r = run({"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(r.out.contains("simulate"));
  EXPECT_TRUE(r.out.contains("check"));
  r = run({"help", "simulate"});
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(r.out.startsWith("Usage: trackstation simulate")) << r.out.toStdString();
  for (const char* opt : {"--plant", "--integrator", "--gains", "--ts", "--initial", "--reference",
                          "--profile", "--seed", "--csv", "--metrics", "--plots", "--quiet"}) {
    EXPECT_TRUE(r.out.contains(opt)) << opt;
  }
  r = run({"simulate", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(r.out.contains("--gains"));
  r = run({"help", "check"});
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(r.out.startsWith("Usage: trackstation check"));
  r = run({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(r.out.startsWith("trackstation ")) << r.out.toStdString();
  r = run({});
  EXPECT_EQ(r.code, 2);
  r = run({"frobnicate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.count('\n'), 1);
}

TEST_F(Cli, SimulateCsvContract) {
  const Result r = run({"simulate", paper_square(), "--csv", path("o.csv"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_TRUE(r.out.isEmpty());
  EXPECT_TRUE(r.err.isEmpty()) << r.err.toStdString();
  QString header;
  const auto rows = csv_rows(path("o.csv"), &header);
  EXPECT_EQ(header, QString::fromLatin1(kHeader));
  ASSERT_EQ(rows.size(), 801u);  // 80 s at 0.1 s, both ends
  const int columns = static_cast<int>(header.split(',').size());
  EXPECT_EQ(columns, 27);
  for (const QStringList& row : rows) ASSERT_EQ(row.size(), columns);

  // Numbers read back exactly: each field is the %.17g of the double it parses to.
  for (std::size_t i = 0; i < rows.size(); i += 37) {
    for (const QString& field : rows[i]) {
      const std::string text = field.toStdString();
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      ASSERT_EQ(*end, '\0') << text;
      char again[64];
      std::snprintf(again, sizeof again, "%.17g", v);
      EXPECT_EQ(text, again);
    }
  }
  // Row 0: the robot starts at the file's robot_initial (0, -0.5, 0), the reference at (0, 0, 0).
  EXPECT_EQ(rows[0][0], "0");
  EXPECT_EQ(rows[0][6].toDouble(), 0.0);
  EXPECT_EQ(rows[0][7].toDouble(), -0.5);
  EXPECT_EQ(rows[0][8].toDouble(), 0.0);
  EXPECT_DOUBLE_EQ(rows.back()[0].toDouble(), 80.0);
  // Table 1 gains in the k columns; the ideal plant never saturates; truth equals odometry.
  EXPECT_EQ(rows[10][23].toDouble(), 0.8);
  EXPECT_EQ(rows[10][24].toDouble(), 3.0);
  EXPECT_EQ(rows[10][25].toDouble(), 0.8);
  for (const QStringList& row : rows) {
    EXPECT_EQ(row[26], "0");
    EXPECT_EQ(row[6], row[20]);
  }
}

TEST_F(Cli, PaperSquareConvergesOnIdealPlant) {
  const Result r = run({"simulate", paper_square(), "--csv", path("o.csv"), "--metrics", path("m.json")});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_TRUE(r.out.contains("paper_square")) << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("RMS"));
  QString header;
  const auto rows = csv_rows(path("o.csv"), &header);
  ASSERT_FALSE(rows.empty());
  const QStringList& last = rows.back();
  const double final_error =
      std::hypot(last[1].toDouble() - last[6].toDouble(), last[2].toDouble() - last[7].toDouble());
  EXPECT_LT(final_error, 0.02);
  const QJsonObject metrics = QJsonDocument::fromJson(read_all(path("m.json"))).object();
  EXPECT_LT(metrics["run"].toObject()["final_position_error_m"].toDouble(1.0), 0.02);
  EXPECT_DOUBLE_EQ(metrics["run"].toObject()["max_position_error_m"].toDouble(), 0.5);  // the initial offset
}

TEST_F(Cli, MetricsJsonIsDeterministicAndComplete) {
  const QStringList common = {"simulate", paper_square(), "--quiet", "--plant", "robot", "--seed", "7"};
  ASSERT_EQ(run(common + QStringList{"--metrics", path("a.json")}).code, 0);
  ASSERT_EQ(run(common + QStringList{"--metrics", path("b.json")}).code, 0);
  const QByteArray a = read_all(path("a.json"));
  ASSERT_FALSE(a.isEmpty());
  EXPECT_EQ(a, read_all(path("b.json")));
  QJsonParseError error;
  const QJsonObject root = QJsonDocument::fromJson(a, &error).object();
  ASSERT_EQ(error.error, QJsonParseError::NoError);
  const QJsonObject settings = root["settings"].toObject();
  EXPECT_EQ(settings["plant"].toString(), "robot");
  EXPECT_EQ(settings["seed"].toInt(), 7);
  EXPECT_EQ(settings["gains"].toObject()["mode"].toString(), "fixed");
  EXPECT_DOUBLE_EQ(settings["sample_time_s"].toDouble(), 0.1);
  EXPECT_DOUBLE_EQ(settings["initial_pose"].toObject()["y_m"].toDouble(), -0.5);
  const QJsonObject run_metrics = root["run"].toObject();
  for (const char* key : {"rms_position_error_m", "max_position_error_m", "rms_abs_e3_rad", "max_abs_e3_rad",
                          "final_position_error_m", "final_abs_e3_rad", "settling_time_s", "max_abs_v_mps",
                          "max_abs_omega_radps", "max_abs_wheel_command_mps", "max_abs_wheel_measured_mps",
                          "saturated_time_s"}) {
    EXPECT_TRUE(run_metrics.contains(key)) << key;
  }
  EXPECT_GE(root["segments"].toArray().size(), 4);
  // Keys in the documented order, not alphabetical.
  EXPECT_LT(a.indexOf("\"format\""), a.indexOf("\"settings\""));
  EXPECT_LT(a.indexOf("\"rms_position_error_m\""), a.indexOf("\"max_position_error_m\""));
  // A different seed gives a different robot run.
  ASSERT_EQ(run({"simulate", paper_square(), "--quiet", "--plant", "robot", "--seed", "8", "--metrics",
                 path("c.json")})
                .code,
            0);
  EXPECT_NE(read_all(path("c.json")), a);
}

TEST_F(Cli, PlotsWritesThreePngs) {
  const Result r = run({"simulate", paper_square(), "--quiet", "--plots", path("plots/run1")});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  for (const char* name : {"xy.png", "velocities.png", "errors.png"}) {
    QImage image;
    ASSERT_TRUE(image.load(path("plots/run1/") + name, "PNG")) << name;
    EXPECT_EQ(image.size(), QSize(1000, 700));
  }
}

/// Runs trackstation with a platform plugin that does not exist: a process that constructs a
/// QApplication (Qt Gui) cannot start, one that does not never notices.
Result run_without_platform(const QStringList& args) {
  return ts::test_support::run_process(QStringLiteral(TS_TRACKSTATION_EXE), args, 120000, {},
                                       {{"QT_QPA_PLATFORM", "ts-no-such-platform"}});
}

TEST_F(Cli, HeadlessCommandsStartNoGuiApplication) {
  // What draws needs the platform: the plots are QWidgets.
  Result r = run_without_platform({"simulate", paper_square(), "--quiet", "--plots", path("plots")});
  EXPECT_NE(r.code, 0) << "a QApplication started without its platform plugin";
  // What does not draw never loads it.
  r = run_without_platform(
      {"simulate", paper_square(), "--quiet", "--csv", path("o.csv"), "--metrics", path("m.json")});
  EXPECT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_TRUE(QFileInfo::exists(path("o.csv")));
  EXPECT_TRUE(QFileInfo::exists(path("m.json")));
  r = run_without_platform({"check", paper_square()});
  EXPECT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_TRUE(r.out.contains("feasible"));
  r = run_without_platform({"help", "compare"});
  EXPECT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_TRUE(r.out.startsWith("Usage: trackstation compare")) << r.out.toStdString();
  r = run_without_platform({"--version"});
  EXPECT_EQ(r.code, 0) << r.err.toStdString();
  r = run_without_platform({"simulate", paper_square(), "--bogus"});
  EXPECT_EQ(r.code, 2) << r.err.toStdString();
  EXPECT_EQ(r.err.count('\n'), 1) << r.err.toStdString();
}

TEST_F(Cli, OptionsAreHonoured) {
  // Scheduled gains, Euler, explicit Ts and initial pose: the CSV shows them.
  Result r = run({"simulate", paper_square(), "--quiet", "--gains", "scheduled:0.2,30", "--integrator",
                  "euler", "--ts", "0.05", "--initial", "0.1,-0.2,0.3", "--csv", path("o.csv")});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  QString header;
  auto rows = csv_rows(path("o.csv"), &header);
  EXPECT_EQ(rows.size(), 1601u);
  EXPECT_EQ(rows[0][6].toDouble(), 0.1);
  EXPECT_EQ(rows[0][7].toDouble(), -0.2);
  EXPECT_EQ(rows[0][8].toDouble(), 0.3);
  // Eq. 21 at v_r = 0.1, omega_r = 0: wn = sqrt(30) * 0.1, k1 = k3 = 2 zeta wn, k2 = g |v_r| = 3.
  EXPECT_NEAR(rows[5][23].toDouble(), 2 * 0.2 * std::sqrt(30.0) * 0.1, 1e-12);
  EXPECT_NEAR(rows[5][24].toDouble(), 3.0, 1e-12);

  // The sampled CSV form instead of a JSON file.
  r = run({"simulate", "--reference", resource("trajectories/table_ellipse.csv"), "--quiet", "--csv",
           path("e.csv")});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  rows = csv_rows(path("e.csv"), &header);
  EXPECT_GT(rows.size(), 10u);

  // Our own file, a profile, the robot plant.
  write_text(path("small.json"), small_trajectory_json());
  r = run({"simulate", path("small.json"), "--plant", "robot", "--profile",
           resource("profiles/paper_robot.json"), "--csv", path("s.csv")});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  rows = csv_rows(path("s.csv"), &header);
  EXPECT_EQ(rows.size(), 101u);
  EXPECT_TRUE(r.out.contains("robot plant"));
}

TEST_F(Cli, UnknownOption) {
  expect_usage_error(QStringList{"simulate", paper_square(), "--frobnicate"} + outputs(), "frobnicate");
}

TEST_F(Cli, BadGains) {
  expect_usage_error(
      QStringList{"simulate", paper_square(), "--gains", "fixed:1,2"} + outputs(),
      "trackstation simulate: --gains: expected fixed:K1,K2,K3 or scheduled:ZETA,G, got 'fixed:1,2'");
  expect_usage_error(QStringList{"simulate", paper_square(), "--gains", "pid:1,2,3"} + outputs(), "--gains");
  expect_usage_error(QStringList{"simulate", paper_square(), "--gains", "fixed:1,x,3"} + outputs(),
                     "--gains");
}

TEST_F(Cli, BadValues) {
  expect_usage_error(QStringList{"simulate", paper_square(), "--plant", "real"} + outputs(), "--plant");
  expect_usage_error(QStringList{"simulate", paper_square(), "--ts", "0"} + outputs(), "--ts");
  expect_usage_error(QStringList{"simulate", paper_square(), "--initial", "1,2"} + outputs(), "--initial");
  expect_usage_error(QStringList{"simulate", paper_square(), "--seed", "-3"} + outputs(), "--seed");
  expect_usage_error(
      QStringList{"simulate", paper_square(), "--plant", "robot", "--integrator", "euler"} + outputs(),
      "--integrator");
}

TEST_F(Cli, MissingFile) {
  expect_usage_error(QStringList{"simulate", path("nope.json")} + outputs(), "nope.json");
  expect_usage_error(
      QStringList{"simulate", paper_square(), "--profile", path("nope_profile.json")} + outputs(),
      "nope_profile.json");
}

TEST_F(Cli, InvalidJsonNamesThePath) {
  QByteArray text = small_trajectory_json();
  text.replace("\"duration_s\": 5 },", "\"duration_s\": -5 },");
  write_text(path("bad.json"), text);
  expect_usage_error(QStringList{"simulate", path("bad.json")} + outputs(), "$.path.segments[0].duration_s");
  write_text(path("broken.json"), "{ \"format\": ");
  expect_usage_error(QStringList{"simulate", path("broken.json")} + outputs(), "broken.json");
}

TEST_F(Cli, TrajectoryAndReferenceAreExclusive) {
  expect_usage_error(
      QStringList{"simulate", paper_square(), "--reference", resource("trajectories/table_ellipse.csv")} +
          outputs(),
      "not both");
  expect_usage_error(QStringList{"simulate"} + outputs(), "TRAJECTORY");
}

TEST_F(Cli, UnwritableOutputWritesNothing) {
  // The metrics file's directory does not exist: the CSV and the plots are not written either.
  expect_usage_error({"simulate", paper_square(), "--csv", path("o.csv"), "--plots", path("plots"),
                      "--metrics", path("no/such/dir/m.json")},
                     "--metrics");
  write_text(path("file"), "x");
  expect_usage_error({"simulate", paper_square(), "--csv", path("o.csv"), "--plots", path("file/plots")},
                     "--plots");
}

TEST_F(Cli, CheckVerdicts) {
  Result r = run({"check", paper_square()});
  EXPECT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_TRUE(r.out.contains("feasible"));
  EXPECT_TRUE(r.out.contains("heading jump")) << r.out.toStdString();  // the square's corners
  EXPECT_TRUE(r.out.contains("poles"));
  EXPECT_TRUE(r.out.contains("wn"));

  // A profile whose wheels cannot reach 0.1 m/s.
  write_text(path("slow.json"), R"({ "format": "trackstation.robot_profile", "version": 1, "name": "slow",
    "limits": { "max_wheel_speed_mps": 0.05 } })");
  r = run({"check", paper_square(), "--profile", path("slow.json")});
  EXPECT_EQ(r.code, 1) << r.err.toStdString() << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("NOT feasible")) << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("excess"));

  write_text(path("bad.json"), "{ \"format\": \"trackstation.trajectory\", \"version\": 1, \"path\": 3 }");
  r = run({"check", path("bad.json")});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.count('\n'), 1);
  EXPECT_TRUE(r.err.contains("$")) << r.err.toStdString();
  r = run({"check", path("missing.json")});
  EXPECT_EQ(r.code, 2);
  r = run({"check", paper_square(), "--bogus"});
  EXPECT_EQ(r.code, 2);
}

TEST_F(Cli, CheckPlots) {
  const Result r = run({"check", paper_square(), "--plots", path("ref")});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  for (const char* name : {"reference_xy.png", "feedforward.png"}) {
    QImage image;
    EXPECT_TRUE(image.load(path("ref/") + name, "PNG")) << name;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Control laws: --controller, --controller-params.

TEST_F(Cli, SimulateEveryControllerConverges) {
  for (const char* law : {"linear", "nonlinear", "kanayama", "periodic", "mpc", "pure-pursuit"}) {
    const QString metrics = path(QString("m_%1.json").arg(law));
    const Result r = run({"simulate", paper_square(), "--controller", law, "--metrics", metrics});
    ASSERT_EQ(r.code, 0) << law << ": " << r.err.toStdString();
    EXPECT_TRUE(r.out.contains(law)) << r.out.toStdString();
    const QJsonObject doc = QJsonDocument::fromJson(read_all(metrics)).object();
    EXPECT_EQ(doc["settings"].toObject()["controller"].toString(), law);
    EXPECT_LT(doc["run"].toObject()["final_position_error_m"].toDouble(1.0), 0.05) << law;
    EXPECT_FALSE(doc["settings"].toObject()["controller_parameters"].toObject().isEmpty()) << law;
  }
}

TEST_F(Cli, SimulateControllerParametersAreUsed) {
  const Result a = run({"simulate", paper_square(), "--controller", "kanayama", "--metrics", path("a.json")});
  const Result b = run({"simulate", paper_square(), "--controller", "kanayama", "--controller-params",
                        "kx=2,ky=60", "--metrics", path("b.json")});
  ASSERT_EQ(a.code, 0);
  ASSERT_EQ(b.code, 0) << b.err.toStdString();
  const QJsonObject pb = QJsonDocument::fromJson(read_all(path("b.json")))
                             .object()["settings"]
                             .toObject()["controller_parameters"]
                             .toObject();
  EXPECT_EQ(pb["kx"].toDouble(), 2.0);
  EXPECT_EQ(pb["ky"].toDouble(), 60.0);
  EXPECT_EQ(pb["ktheta"].toDouble(), 8.0);
  EXPECT_NE(read_all(path("a.json")), read_all(path("b.json")));
  // --gains feeds the nonlinear law too.
  const Result c = run({"simulate", paper_square(), "--controller", "nonlinear", "--gains",
                        "scheduled:0.3,20", "--metrics", path("c.json")});
  ASSERT_EQ(c.code, 0) << c.err.toStdString();
  const QJsonObject gc =
      QJsonDocument::fromJson(read_all(path("c.json"))).object()["settings"].toObject()["gains"].toObject();
  EXPECT_EQ(gc["mode"].toString(), "scheduled");
  EXPECT_EQ(gc["zeta"].toDouble(), 0.3);
}

TEST_F(Cli, BadControllerOptions) {
  expect_usage_error(QStringList{"simulate", paper_square(), "--controller", "pid"} + outputs(),
                     "trackstation simulate: --controller: expected "
                     "linear|nonlinear|kanayama|periodic|mpc|pure-pursuit, got 'pid'");
  expect_usage_error(
      QStringList{"simulate", paper_square(), "--controller", "kanayama", "--controller-params", "kz=1"} +
          outputs(),
      "controller kanayama: unknown parameter 'kz' (parameters: kx, ky, ktheta)");
  expect_usage_error(
      QStringList{"simulate", paper_square(), "--controller", "mpc", "--controller-params", "horizon=0"} +
          outputs(),
      "controller mpc: parameter horizon = 0: must be >= 1");
  expect_usage_error(
      QStringList{"simulate", paper_square(), "--controller", "periodic", "--controller-params", "kx"} +
          outputs(),
      "--controller-params: expected NAME=VALUE");
  expect_usage_error(
      QStringList{"simulate", paper_square(), "--controller", "periodic", "--gains", "fixed:1,2,3"} +
          outputs(),
      "--gains: applies to the linear and nonlinear laws");
  expect_usage_error(
      QStringList{"simulate", paper_square(), "--gains", "fixed:1,2,3", "--controller-params", "k1=2"} +
          outputs(),
      "--gains and --controller-params both set the gains");
}

// ---------------------------------------------------------------------------------------------
// compare and sweep.

TEST_F(Cli, CompareWritesPlotsAndTables) {
  const QString out = path("cmp");
  const Result r = run({"compare", paper_square(), "--controllers", "linear,kanayama,pure-pursuit",
                        "--params", "kanayama:kx=1", "--scenario", "latency:delay_s=0.02", "--out", out});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  for (const char* f : {"xy.png", "errors.png", "metrics.png"}) {
    QImage image(QDir(out).filePath(f));
    EXPECT_FALSE(image.isNull()) << f;
  }
  const QStringList csv =
      QString::fromUtf8(read_all(QDir(out).filePath("metrics.csv"))).split('\n', Qt::SkipEmptyParts);
  ASSERT_EQ(csv.size(), 4);
  EXPECT_TRUE(
      csv[0].startsWith("controller,rms_position_error_m,max_position_error_m,final_position_error_m,"
                        "max_abs_e3_rad,settling_after_corners_s,control_effort_mps,saturated_time_s,"
                        "parameters"));
  EXPECT_TRUE(csv[2].startsWith("kanayama,"));
  EXPECT_TRUE(csv[2].endsWith("\"kx=1,ky=30,ktheta=8\""));
  const QString md = QString::fromUtf8(read_all(QDir(out).filePath("metrics.md")));
  EXPECT_TRUE(md.contains("| pure-pursuit |"));
  EXPECT_TRUE(r.out.contains("scenario latency delay_s=0.02")) << r.out.toStdString();
  // The same command again: byte-identical tables (same trajectory, plant, seed and scenario).
  const Result again =
      run({"compare", paper_square(), "--controllers", "linear,kanayama,pure-pursuit", "--params",
           "kanayama:kx=1", "--scenario", "latency:delay_s=0.02", "--out", path("cmp2"), "--quiet"});
  ASSERT_EQ(again.code, 0);
  EXPECT_TRUE(again.out.isEmpty());
  EXPECT_EQ(read_all(QDir(out).filePath("metrics.csv")), read_all(path("cmp2/metrics.csv")));
}

TEST_F(Cli, CompareUsageErrors) {
  const auto expect_error = [&](const QStringList& args, const QString& needle) {
    const Result r = run(QStringList{"compare", paper_square()} + args);
    EXPECT_EQ(r.code, 2) << r.err.toStdString();
    EXPECT_EQ(r.err.count('\n'), 1) << r.err.toStdString();
    EXPECT_TRUE(r.err.contains(needle)) << r.err.toStdString();
    EXPECT_FALSE(QFileInfo::exists(path("o")));
  };
  expect_error({"--out", path("o")}, "missing --controllers");
  expect_error({"--controllers", "linear,pid", "--out", path("o")},
               "--controllers: unknown controller 'pid'");
  expect_error({"--controllers", "linear,linear", "--out", path("o")}, "--controllers: linear given twice");
  expect_error({"--controllers", "linear", "--params", "mpc:horizon=3", "--out", path("o")},
               "--params: expected LAW:K=V,... for a law of --controllers");
  expect_error({"--controllers", "kanayama", "--params", "kanayama:kz=3", "--out", path("o")},
               "unknown parameter 'kz'");
  expect_error({"--controllers", "linear", "--plant", "ideal", "--scenario", "slip", "--out", path("o")},
               "--scenario: the scenarios act on the wheel-level robot");
  expect_error({"--controllers", "linear", "--scenario", "ice", "--out", path("o")},
               "unknown scenario 'ice'");
  expect_error({"--controllers", "linear"}, "missing --out DIR");
}

TEST_F(Cli, SweepIsReproducibleAcrossThreadCountsAndWritesTheBestSet) {
  const QStringList common{
      "sweep",          paper_square(), "--controller", "kanayama",   "--param",
      "kx=0.4:1.2:0.4", "--param",      "ky=20:40:10",  "--scenario", "encoder-noise:std_counts=30"};
  const Result one = run(common + QStringList{"--threads", "1", "--out", path("s1")});
  ASSERT_EQ(one.code, 0) << one.err.toStdString();
  const Result two = run(common + QStringList{"--threads", "2", "--out", path("s2")});
  ASSERT_EQ(two.code, 0) << two.err.toStdString();
  const QByteArray csv = read_all(path("s1/results.csv"));
  EXPECT_EQ(csv, read_all(path("s2/results.csv")));  // byte for byte, whatever the thread count
  EXPECT_EQ(read_all(path("s1/best.json")), read_all(path("s2/best.json")));
  EXPECT_EQ(QString::fromUtf8(csv).count('\n'), 1 + 9);                     // header + 3 x 3 grid
  EXPECT_TRUE(one.err.contains("100% 9/9 runs")) << one.err.toStdString();  // progress on stderr
  EXPECT_FALSE(QImage(path("s1/heatmap.png")).isNull());
  // The best set loads as the controller of simulate and reproduces the sweep's metric run.
  const QJsonObject best = QJsonDocument::fromJson(read_all(path("s1/best.json"))).object();
  EXPECT_EQ(best["format"].toString(), "trackstation.controller");
  EXPECT_EQ(best["controller"].toString(), "kanayama");
  EXPECT_TRUE(best["parameters"].toObject().contains("ktheta"));
  const Result sim =
      run({"simulate", paper_square(), "--plant", "robot", "--scenario", "encoder-noise:std_counts=30",
           "--controller-file", path("s1/best.json"), "--quiet"});
  EXPECT_EQ(sim.code, 0) << sim.err.toStdString();
}

TEST_F(Cli, ShardedSweepMergesToTheSameBytesAsOneMachine) {
  const QStringList common{
      "sweep",          paper_square(), "--controller", "kanayama",   "--param",
      "kx=0.4:1.2:0.4", "--param",      "ky=20:40:10",  "--scenario", "encoder-noise:std_counts=30"};
  ASSERT_EQ(run(common + QStringList{"--threads", "2", "--quiet", "--out", path("whole")}).code, 0);
  for (int k = 0; k < 3; ++k) {
    const QString shard = QString::number(k) + "/3";
    const Result r = run(common + QStringList{"--threads", QString::number(k + 1), "--shard", shard, "--out",
                                              path("p" + QString::number(k))});
    ASSERT_EQ(r.code, 0) << r.err.toStdString();
    EXPECT_TRUE(r.out.contains("shard " + shard + ": 3 of 9 runs")) << r.out.toStdString();
    EXPECT_FALSE(QFileInfo::exists(path("p" + QString::number(k) + "/results.csv")));
  }
  // Each shard's rows: every third point of the unsharded results.csv, the same bytes.
  const QStringList whole = QString::fromUtf8(read_all(path("whole/results.csv"))).split('\n');
  const QStringList part = QString::fromUtf8(read_all(path("p1/partial.csv"))).split('\n');
  ASSERT_EQ(part.size(), 1 + 3 + 1);
  EXPECT_EQ(part[0], whole[0]);
  EXPECT_EQ(part[1], whole[1 + 1]);
  EXPECT_EQ(part[3], whole[1 + 7]);
  const QJsonObject manifest = QJsonDocument::fromJson(read_all(path("p1/manifest.json"))).object();
  EXPECT_EQ(manifest["shard"].toInt(), 1);
  EXPECT_EQ(manifest["shards"].toInt(), 3);
  EXPECT_EQ(manifest["points"].toInt(), 9);
  EXPECT_EQ(manifest["trajectory_sha256"].toString().size(), 64);

  const Result merged = run({"sweep-merge", path("p2"), path("p0"), path("p1"), "--out", path("merged")});
  ASSERT_EQ(merged.code, 0) << merged.err.toStdString();
  EXPECT_TRUE(merged.out.contains("3 shards, 9 runs of kanayama")) << merged.out.toStdString();
  for (const char* f : {"results.csv", "best.json", "heatmap.png"}) {
    const QByteArray a = read_all(path("whole/") + f), b = read_all(path("merged/") + f);
    EXPECT_FALSE(a.isEmpty()) << f;
    EXPECT_TRUE(a == b) << f << " differs from the unsharded sweep's";  // byte for byte
  }
}

TEST_F(Cli, SweepMergeRefusesIncompleteOrForeignShardsAndWritesNothing) {
  const QStringList common{"sweep",   paper_square(), "--plant", "ideal", "--param", "zeta=0.5:0.9:0.2",
                           "--param", "g=40:60:20",   "--quiet"};
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(run(common +
                  QStringList{"--shard", QString::number(k) + "/3", "--out", path("p" + QString::number(k))})
                  .code,
              0);
  }
  // Another sweep's shard 1 (a different grid), and shard 1 of a sweep cut in two.
  ASSERT_EQ(run({"sweep", paper_square(), "--plant", "ideal", "--param", "zeta=0.5:0.9:0.2", "--param",
                 "g=40:80:20", "--quiet", "--shard", "1/3", "--out", path("other")})
                .code,
            0);
  ASSERT_EQ(run(common + QStringList{"--shard", "1/2", "--out", path("half")}).code, 0);
  // A truncated partial result.
  QDir().mkpath(path("cut"));
  QFile::copy(path("p1/manifest.json"), path("cut/manifest.json"));
  QList<QByteArray> lines = read_all(path("p1/partial.csv")).split('\n');  // header, 1, 4, ""
  ASSERT_EQ(lines.size(), 4);
  lines.removeAt(2);
  const QByteArray rows = lines.join('\n');
  {
    QFile f(path("cut/partial.csv"));
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(rows);
  }
  const auto expect_error = [&](const QStringList& dirs, const QString& needle) {
    const Result r = run(QStringList{"sweep-merge"} + dirs + QStringList{"--out", path("m")});
    EXPECT_EQ(r.code, 2) << r.err.toStdString();
    EXPECT_EQ(r.err.count('\n'), 1) << r.err.toStdString();
    EXPECT_TRUE(r.err.contains(needle)) << r.err.toStdString();
    EXPECT_FALSE(QFileInfo::exists(path("m")));
  };
  expect_error({path("p0"), path("p2")}, "shard 1 of 3 missing");
  expect_error({path("p0"), path("p1"), path("p2"), path("p1")},
               "shard 1/3 (" + path("p1") + ") given twice");
  expect_error({path("p0"), path("other"), path("p2")},
               "shard 1/3 (" + path("other") + ") is from a different sweep");
  expect_error({path("p0"), path("half"), path("p2")}, "(" + path("half") + ") is from a different sweep");
  expect_error({path("p0"), path("cut"), path("p2")}, path("cut/partial.csv") + ": point 4 missing");
  expect_error({path("p0"), path("nowhere"), path("p2")}, path("nowhere") + ": not a directory");
  expect_error({path("p0"), path("whole-missing")}, "not a directory");
  expect_error({}, "missing the shards' directories");
  // The merge of every shard works.
  EXPECT_EQ(run({"sweep-merge", path("p0"), path("p1"), path("p2"), "--out", path("m"), "--quiet"}).code, 0);
}

TEST_F(Cli, SweepUsageErrors) {
  const auto expect_error = [&](const QStringList& args, const QString& needle) {
    const Result r = run(QStringList{"sweep", paper_square(), "--quiet"} + args);
    EXPECT_EQ(r.code, 2) << r.err.toStdString();
    EXPECT_EQ(r.err.count('\n'), 1) << r.err.toStdString();
    EXPECT_TRUE(r.err.contains(needle)) << r.err.toStdString();
    EXPECT_FALSE(QFileInfo::exists(path("o")));
  };
  expect_error({"--out", path("o")}, "missing --param");
  expect_error({"--param", "kx=0:1:0.5", "--out", path("o")}, "--param kx: not a parameter of linear");
  expect_error({"--param", "zeta=1:0:0.5", "--out", path("o")}, "TO must not be below FROM");
  expect_error({"--param", "zeta=0.1:1", "--out", path("o")}, "expected NAME=FROM:TO:STEP");
  expect_error({"--param", "zeta=0.1:1:0.1", "--metric", "speed", "--out", path("o")},
               "unknown metric 'speed'");
  expect_error({"--param", "zeta=0.1:1:0.1", "--threads", "0", "--out", path("o")}, "--threads");
  expect_error({"--param", "zeta=0.1:1:0.1"}, "missing --out DIR");
  expect_error({"--param", "zeta=0.1:1:0.1", "--refine", "1", "--shard", "0/2", "--out", path("o")},
               "--refine cannot be used with --shard: refinement needs the global best");
  expect_error({"--param", "zeta=0.1:1:0.1", "--shard", "2/2", "--out", path("o")},
               "--shard: expected K/N with 0 <= K < N");
  expect_error({"--param", "zeta=0.1:1:0.1", "--shard", "1", "--out", path("o")}, "--shard: expected K/N");
  write_text(path("bad.json"),
             R"({"format": "trackstation.controller", "version": 1, "controller": "kanayama",
    "parameters": {"kx": -1}})");
  const Result r = run({"simulate", paper_square(), "--controller-file", path("bad.json")});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.err.contains("bad.json: $.parameters: controller kanayama: parameter kx = -1"))
      << r.err.toStdString();
}

// Regression (issue 13): on a screen exactly the default window's size (Xvfb 1600x1000, no window
// manager) `gui` opened its 1600x1000 window at (79, 49), off the screen's right and bottom. The
// first start fits the screen's available area, frame included. Here: the offscreen platform with
// one 1600x1000 screen (its windows have a frame of a few pixels); the window's geometry as it
// saved it at the end.
TEST_F(Cli, GuiFirstStartFitsAScreenOfTheDefaultSize) {
  const QString screens = path("screen.json");
  write_text(screens, R"({ "screens": [ { "name": "screen-1600x1000", "x": 0, "y": 0,
                       "width": 1600, "height": 1000, "logicalDpi": 96, "logicalBaseDpi": 96, "dpr": 1 } ] })");
  QProcess gui;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("QT_QPA_PLATFORM", "offscreen:configfile=" + screens);
  gui.setProcessEnvironment(env);
  gui.start(QStringLiteral(TS_TRACKSTATION_EXE),
            {"gui", "--simulated", "--trajectory", paper_square(), "--screenshot", path("shot.png"),
             "--quit-when-done", "--settings", path("gui.ini"), "--log-dir", path("logs")});
  ASSERT_TRUE(gui.waitForFinished(120000));
  ASSERT_EQ(gui.exitCode(), 0) << gui.readAllStandardError().toStdString();
  // QWidget::saveGeometry(): magic, version 3.0, frame geometry, normal geometry, screen, maximized,
  // full screen, screen width, geometry.
  const QByteArray saved =
      QSettings(path("gui.ini"), QSettings::IniFormat).value("window/geometry").toByteArray();
  QDataStream in(saved);
  in.setVersion(QDataStream::Qt_4_0);
  quint32 magic = 0;
  quint16 major = 0, minor = 0;
  QRect frame, normal;
  in >> magic >> major >> minor >> frame >> normal;
  ASSERT_EQ(magic, 0x1D9D0CBu);
  ASSERT_EQ(major, 3);
  const QRect screen(0, 0, 1600, 1000);
  EXPECT_TRUE(screen.contains(frame))
      << "frame at (" << frame.x() << ", " << frame.y() << ") " << frame.width() << "x" << frame.height();
  // As large as fits: the frame fills the screen.
  EXPECT_EQ(frame.size(), screen.size());
  EXPECT_EQ(QImage(path("shot.png")).size(), normal.size());  // the window itself, without its frame
}

// ---------------------------------------------------------------------------------------------
// Keys (docs/cli.md "trackstation key").

namespace {

/// A process with XDG_DATA_HOME (the default key's place) in `data_home`.
Result run_with_data_home(const QStringList& args, const QString& data_home) {
  return ts::test_support::run_process(QStringLiteral(TS_TRACKSTATION_EXE), args, 60000, {},
                                       {{"XDG_DATA_HOME", data_home}});
}

unsigned mode_of(const QString& path) {
  struct stat st {};
  if (::stat(QFile::encodeName(path).constData(), &st) != 0) return 0xFFFF;
  return static_cast<unsigned>(st.st_mode & 07777);
}

void write_key(const QString& path, const QByteArray& text, unsigned mode) {
  write_text(path, text);
  ASSERT_EQ(::chmod(QFile::encodeName(path).constData(), mode), 0);
}

const QByteArray kGoodKeyText =
    "trackstation-key-v1 000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f\n";

TEST_F(Cli, KeyNewWritesAnOwnerOnlyKeyFileOnceAndPrintsOnlyItsCheckValue) {
  const QString key = path("keys/robot-0.key");  // the directory is made, owner-only
  Result r = run({"key", "new", key});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_TRUE(r.err.isEmpty()) << r.err.toStdString();
  EXPECT_EQ(mode_of(key), 0600u);
  EXPECT_EQ(mode_of(path("keys")), 0700u);
  const QByteArray text = read_all(key);
  ASSERT_EQ(text.size(), static_cast<qsizetype>(ts::link::kKeyFileSize));
  const auto parsed = ts::link::parse_key_file(std::span<const char>(text.constData(), text.size()));
  ASSERT_EQ(parsed.error, ts::link::KeyFileError::kNone);
  // stdout: the check value of that key, and nothing of the key itself.
  const ts::link::KeySchedule keys(parsed.key);
  char check[16];
  std::snprintf(check, sizeof check, "%08x", static_cast<unsigned>(keys.check_value()));
  EXPECT_EQ(r.out.toStdString(), std::string("key check ") + check + "\n");
  const QByteArray hex = text.mid(20, 64);
  for (qsizetype at = 0; at + 8 <= hex.size(); at += 8)
    EXPECT_FALSE(r.out.toLatin1().contains(hex.mid(at, 8))) << r.out.toStdString();

  // Again: refused, the file untouched.
  r = run({"key", "new", key});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.count('\n'), 1) << r.err.toStdString();
  EXPECT_TRUE(r.err.contains(key + ": exists; a key file is never overwritten")) << r.err.toStdString();
  EXPECT_EQ(read_all(key), text);
  EXPECT_EQ(mode_of(key), 0600u);

  // Two new keys differ.
  ASSERT_EQ(run({"key", "new", path("other.key")}).code, 0);
  EXPECT_NE(read_all(path("other.key")).mid(20, 64), hex);
}

TEST_F(Cli, KeyUsageErrors) {
  expect_usage_error({"key"}, "missing ACTION");
  expect_usage_error({"key", "rotate", path("k.key")}, "unknown action 'rotate'");
  expect_usage_error({"key", "new"}, "key new: missing FILE");
  expect_usage_error({"key", "new", "--port", "/dev/null", path("k.key")},
                     "--port: applies to key provision only");
  expect_usage_error({"key", "provision", path("k.key")}, "missing --port DEVICE");
  expect_usage_error({"key", "provision", "--port", "/dev/null", path("missing.key")},
                     path("missing.key") + ": no such file");
  EXPECT_FALSE(QFileInfo::exists(path("k.key")));
}

TEST_F(Cli, AMalformedKeyFileIsRefusedWithItsLineAndColumn) {
  const QString bad = path("bad.key");
  QByteArray text = kGoodKeyText;
  text[40] = 'G';  // the 21st hex digit, column 41
  write_key(bad, text, 0600);
  Result r = run({"run", "--port", "/nonexistent/ttyTS", "--trajectory", paper_square(), "--key-file", bad});
  EXPECT_EQ(r.code, 2) << r.err.toStdString();
  EXPECT_EQ(r.err.count('\n'), 1) << r.err.toStdString();
  EXPECT_TRUE(r.err.startsWith("trackstation run: --key-file: " + bad + ":1:41: ")) << r.err.toStdString();
  // The same for gui, and for key provision (before any device is opened).
  r = run({"gui", "--port", "/nonexistent/ttyTS", "--key-file", bad, "--quit-when-done"});
  EXPECT_EQ(r.code, 2) << r.err.toStdString();
  EXPECT_TRUE(r.err.contains(bad + ":1:41: ")) << r.err.toStdString();
  r = run({"key", "provision", "--port", "/nonexistent/ttyTS", bad});
  EXPECT_EQ(r.code, 2) << r.err.toStdString();
  EXPECT_TRUE(r.err.contains(bad + ":1:41: ")) << r.err.toStdString();
  write_key(bad, "trackstation-key-v2 00\n", 0600);
  r = run({"run", "--port", "/nonexistent/ttyTS", "--trajectory", paper_square(), "--key-file", bad});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.err.contains(bad + ":1:")) << r.err.toStdString();
}

TEST_F(Cli, AKeyFileOthersMayReadIsRefused) {
  const QString key = path("open.key");
  write_key(key, kGoodKeyText, 0644);
  const Result r =
      run({"run", "--port", "/nonexistent/ttyTS", "--trajectory", paper_square(), "--key-file", key});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(
      r.err.contains(key + ": a key must be readable by its owner only (mode 0644); chmod 600 " + key))
      << r.err.toStdString();
  expect_usage_error({"run", "--simulated", "--trajectory", paper_square(), "--key-file", key},
                     "--key-file: applies to --port only");
}

TEST_F(Cli, RunTakesRobotNsKeyFromTheDefaultPlaceWhenThereIsOne) {
  const QString home = path("data");
  const QString keys = home + "/trackstation/keys";
  ASSERT_TRUE(QDir().mkpath(keys));
  ASSERT_EQ(::chmod(QFile::encodeName(keys).constData(), 0700), 0);
  // Robot 3's default key is read (a malformed one says so); robot 0 has none: no key, the device is tried.
  QByteArray text = kGoodKeyText;
  text[30] = 'x';
  write_key(keys + "/robot-3.key", text, 0600);
  Result r = run_with_data_home(
      {"run", "--port", "/nonexistent/ttyTS", "--trajectory", paper_square(), "--robot-id", "3", "--quiet"},
      home);
  EXPECT_EQ(r.code, 2) << r.err.toStdString();
  EXPECT_TRUE(r.err.contains(keys + "/robot-3.key:1:31: ")) << r.err.toStdString();
  r = run_with_data_home({"run", "--port", "/nonexistent/ttyTS", "--trajectory", paper_square(), "--quiet"},
                         home);
  EXPECT_EQ(r.code, 4) << r.err.toStdString();
  EXPECT_TRUE(r.err.contains("cannot open the device")) << r.err.toStdString();
  // A keys directory others may enter is refused.
  ASSERT_EQ(::chmod(QFile::encodeName(keys).constData(), 0755), 0);
  write_key(keys + "/robot-3.key", kGoodKeyText, 0600);
  r = run_with_data_home(
      {"run", "--port", "/nonexistent/ttyTS", "--trajectory", paper_square(), "--robot-id", "3", "--quiet"},
      home);
  EXPECT_EQ(r.code, 2) << r.err.toStdString();
  EXPECT_TRUE(r.err.contains("chmod 700 " + keys)) << r.err.toStdString();
}

}  // namespace
