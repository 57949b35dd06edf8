// trackstation simulate --log and run --log (docs/log-format.md), on the real executable.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QTemporaryDir>
#include <memory>

#include "trackstation/logs/log_reader.hpp"
#include "trackstation/test_support/test_support.hpp"

namespace {

using ts::logs::read_log;
using ts::test_support::paper_square;
using Result = ts::test_support::ProcessResult;

Result run(const QStringList& args) {
  return ts::test_support::run_process(QStringLiteral(TS_TRACKSTATION_EXE), args, 300000);
}

/// The CSV as rows of column -> text.
std::vector<std::map<std::string, std::string>> read_csv(const QString& path) {
  QFile f(path);
  EXPECT_TRUE(f.open(QIODevice::ReadOnly));
  const QList<QByteArray> lines = f.readAll().split('\n');
  const QList<QByteArray> names = lines.front().split(',');
  std::vector<std::map<std::string, std::string>> rows;
  for (qsizetype i = 1; i < lines.size(); ++i) {
    if (lines[i].isEmpty()) continue;
    const QList<QByteArray> cells = lines[i].split(',');
    EXPECT_EQ(cells.size(), names.size());
    std::map<std::string, std::string> row;
    for (qsizetype c = 0; c < names.size() && c < cells.size(); ++c)
      row[names[c].toStdString()] = cells[c].toStdString();
    rows.push_back(std::move(row));
  }
  return rows;
}

void expect_one_line_exit_2(const Result& r, const std::string& needle) {
  EXPECT_EQ(r.code, 2) << r.err.toStdString();
  EXPECT_EQ(r.err.count('\n'), 1) << r.err.toStdString();
  EXPECT_TRUE(r.err.contains(QString::fromStdString(needle))) << r.err.toStdString();
}

TEST(SimulateLog, ReadsBackEqualToTheCsvInEveryColumn) {
  QTemporaryDir dir;
  const QString log = dir.filePath("square.mcap");
  const QString csv = dir.filePath("square.csv");
  const Result r = run(
      {"simulate", paper_square(), "--plant", "robot", "--seed", "3", "--log", log, "--csv", csv, "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  const auto rows = read_csv(csv);
  const ts::logs::LogContents c = read_log(log);
  EXPECT_TRUE(c.complete);
  EXPECT_TRUE(c.data_crc_ok);
  EXPECT_TRUE(c.warnings.empty());
  ASSERT_EQ(rows.size(), 801U);
  ASSERT_EQ(c.telemetry.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ts::logs::TelemetryRecord& t = c.telemetry[i];
    for (const ts::logs::TelemetryField& f : ts::logs::kTelemetryFields) {
      ASSERT_TRUE(rows[i].contains(f.name)) << f.name;
      const double want = std::strtod(rows[i].at(f.name).c_str(), nullptr);
      ASSERT_EQ(t.*f.member, want) << "row " << i << " column " << f.name;
    }
    ASSERT_TRUE(t.saturated);
    EXPECT_EQ(*t.saturated, rows[i].at("saturated") == "1") << i;
    EXPECT_EQ(t.log_time_ns, static_cast<std::uint64_t>(std::llround(t.t * 1e9))) << i;
  }
  ASSERT_TRUE(c.header);
  EXPECT_EQ(c.header->source, "simulate");
  EXPECT_EQ(c.header->time_base, "simulated");
  EXPECT_EQ(c.header->seed, 3U);
  EXPECT_EQ(c.header->trajectory_name, "paper_square");
  EXPECT_EQ(c.header->trajectory.size(), 801U);
  EXPECT_EQ(c.header->sample_time_s, 0.1);
  EXPECT_EQ(c.header->trajectory_hash.size(), 10U);
  EXPECT_NE(c.header->trajectory_text.find("\"format\""), std::string::npos);
  EXPECT_NE(c.header->profile_json.find("trackstation.robot_profile"), std::string::npos);
  ASSERT_EQ(c.events.size(), 2U);
  EXPECT_EQ(c.events.front().kind, "start");
  EXPECT_EQ(c.events.back().kind, "finished");
}

TEST(SimulateLog, AnExistingPathIsRefusedAndKept) {
  QTemporaryDir dir;
  const QString log = dir.filePath("old.mcap");
  {
    QFile f(log);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write("previous run");
  }
  const Result r = run({"simulate", paper_square(), "--log", log, "--quiet"});
  expect_one_line_exit_2(r, "trackstation simulate: --log: " + log.toStdString() + ": exists");
  QFile f(log);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  EXPECT_EQ(f.readAll(), QByteArray("previous run"));
}

TEST(SimulateLog, AnUncreatablePathIsABadOption) {
  QTemporaryDir dir;
  const QString log = dir.filePath("missing/dir/run.mcap");
  const Result r = run({"simulate", paper_square(), "--log", log, "--csv", dir.filePath("x.csv"), "--quiet"});
  expect_one_line_exit_2(r, "trackstation simulate: --log");
  EXPECT_FALSE(QFileInfo::exists(dir.filePath("x.csv")));
}

TEST(RunLog, SimulatedRunLogsHeaderTelemetryRawFramesEventsAndStats) {
  QTemporaryDir dir;
  const QString log = dir.filePath("run.mcap");
  const QString csv = dir.filePath("run.csv");
  const Result r = run({"run", "--simulated", "--trajectory", paper_square(), "--seed", "2", "--log", log,
                        "--csv", csv, "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  const ts::logs::LogContents c = read_log(log);
  EXPECT_TRUE(c.complete);
  EXPECT_TRUE(c.warnings.empty());
  ASSERT_TRUE(c.header);
  EXPECT_EQ(c.header->source, "run");
  EXPECT_EQ(c.header->time_base, "wall_clock_since_start");
  EXPECT_EQ(c.header->firmware_version, "0.1.0");
  EXPECT_EQ(c.header->seed, 2U);
  EXPECT_EQ(c.header->trajectory.size(), 801U);

  // Telemetry: the run CSV's columns (theta there is unwrapped; the log keeps the robot's [-pi, pi]).
  const auto rows = read_csv(csv);
  ASSERT_EQ(c.telemetry.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ts::logs::TelemetryRecord& t = c.telemetry[i];
    for (const ts::logs::TelemetryField& f : ts::logs::kTelemetryFields) {
      if (!rows[i].contains(f.name)) {
        EXPECT_TRUE(std::isnan(t.*f.member)) << f.name;
        continue;
      }
      const double want = std::strtod(rows[i].at(f.name).c_str(), nullptr);
      if (std::string(f.name) == "theta") {
        EXPECT_NEAR(std::remainder(t.theta - want, 2 * M_PI), 0.0, 1e-9) << i;
      } else {
        ASSERT_EQ(t.*f.member, want) << "row " << i << " column " << f.name;
      }
    }
    ASSERT_TRUE(t.flags);
    EXPECT_EQ(std::to_string(*t.flags), rows[i].at("flags")) << i;
  }
  // Every frame the station received, delimiter included; their bytes add up to the link's count.
  ASSERT_FALSE(c.raw_frames.empty());
  std::uint64_t bytes = 0;
  for (const auto& f : c.raw_frames) {
    EXPECT_EQ(f.direction, "rx");
    ASSERT_FALSE(f.bytes.empty());
    EXPECT_EQ(f.bytes.back(), 0);
    bytes += f.bytes.size();
  }
  ASSERT_FALSE(c.link_stats.empty());
  std::map<std::string, double> last(c.link_stats.back().values.begin(), c.link_stats.back().values.end());
  EXPECT_EQ(static_cast<double>(bytes), last.at("rx_bytes"));
  std::vector<std::string> kinds;
  for (const auto& e : c.events) kinds.push_back(e.kind);
  for (const char* kind : {"connect", "upload", "verified", "start", "finished"})
    EXPECT_NE(std::find(kinds.begin(), kinds.end(), kind), kinds.end()) << kind;
}

TEST(RunLog, AnExistingPathIsRefusedBeforeAnythingRuns) {
  QTemporaryDir dir;
  const QString log = dir.filePath("old.mcap");
  {
    QFile f(log);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  }
  const Result r = run({"run", "--simulated", "--trajectory", paper_square(), "--log", log, "--quiet"});
  expect_one_line_exit_2(r, "trackstation run: --log: " + log.toStdString() + ": exists");
}

}  // namespace

// --- report and export -------------------------------------------------------------------

QByteArray read_all(const QString& path) {
  QFile f(path);
  EXPECT_TRUE(f.open(QIODevice::ReadOnly)) << path.toStdString();
  return f.readAll();
}

/// A small simulated log (the paper square on the robot plant) and its CSV.
struct SimulatedLog {
  QTemporaryDir dir;
  QString log, csv;
};
std::unique_ptr<SimulatedLog> simulated_log() {
  auto s = std::make_unique<SimulatedLog>();
  s->log = s->dir.filePath("run.mcap");
  s->csv = s->dir.filePath("run.csv");
  const Result r =
      run({"simulate", paper_square(), "--plant", "robot", "--quiet", "--log", s->log, "--csv", s->csv});
  EXPECT_EQ(r.code, 0) << r.err.toStdString();
  return s;
}

TEST(ReportCli, WritesThePageAndDeterministicMetrics) {
  const auto s = simulated_log();
  const QString a = s->dir.filePath("a"), b = s->dir.filePath("b");
  const Result ra = run({"report", s->log, "--out", a});
  ASSERT_EQ(ra.code, 0) << ra.err.toStdString();
  const Result rb = run({"report", s->log, "--out", b});
  ASSERT_EQ(rb.code, 0) << rb.err.toStdString();
  for (const char* f : {"report.html", "metrics.json", "xy.png", "xy.svg", "velocities.png", "errors.svg"})
    EXPECT_TRUE(QFileInfo::exists(a + "/" + f)) << f;
  EXPECT_EQ(read_all(a + "/metrics.json"), read_all(b + "/metrics.json"));  // byte-identical
  const QByteArray html = read_all(a + "/report.html");
  EXPECT_TRUE(html.contains("data:image/png;base64,"));
  EXPECT_FALSE(html.contains("http://"));
  EXPECT_FALSE(html.contains("https://"));
}

TEST(ReportCli, NamesTheLawAndItsParametersNotAGainModeItHasNot) {
  // kanayama has no fixed/scheduled gain mode: the table and the titles name the law and its
  // parameters; nonlinear has one, and its name is said with it.
  QTemporaryDir dir;
  const QString kanayama = dir.filePath("k.mcap"), nonlinear = dir.filePath("n.mcap");
  ASSERT_EQ(run({"simulate", paper_square(), "--controller", "kanayama", "--log", kanayama, "--quiet"}).code,
            0);
  ASSERT_EQ(run({"simulate", paper_square(), "--controller", "nonlinear", "--gains", "scheduled:0.2,30",
                 "--log", nonlinear, "--quiet"})
                .code,
            0);
  const Result k = run({"report", kanayama, "--out", dir.filePath("k"), "--quiet"});
  ASSERT_EQ(k.code, 0) << k.err.toStdString();
  const QByteArray k_metrics = read_all(dir.filePath("k/metrics.json"));
  EXPECT_TRUE(k_metrics.contains("\"gains\": \"kanayama ktheta=8 kx=0.8 ky=30\"")) << k_metrics.toStdString();
  const QByteArray k_xy = read_all(dir.filePath("k/xy.svg"));
  EXPECT_TRUE(k_xy.contains("ideal plant, kanayama ktheta=8 kx=0.8 ky=30"));
  EXPECT_FALSE(k_xy.contains("gains"));
  const Result n = run({"report", nonlinear, "--out", dir.filePath("n"), "--quiet"});
  ASSERT_EQ(n.code, 0) << n.err.toStdString();
  const QByteArray n_metrics = read_all(dir.filePath("n/metrics.json"));
  EXPECT_TRUE(n_metrics.contains("\"gains\": \"nonlinear, scheduled g=30 zeta=0.2\""))
      << n_metrics.toStdString();
  EXPECT_TRUE(read_all(dir.filePath("n/xy.svg")).contains("ideal plant, nonlinear, scheduled gains"));
}

TEST(ReportCli, FailIfSetsExitCode3OnlyWhenAThresholdIsCrossed) {
  const auto s = simulated_log();
  const Result crossed = run({"report", s->log, "--out", s->dir.filePath("r1"), "--fail-if",
                              "rms_position_error_m>0.001", "--fail-if", "max_abs_v_mps>10"});
  EXPECT_EQ(crossed.code, 3) << crossed.err.toStdString();
  EXPECT_TRUE(crossed.err.contains("rms_position_error_m")) << crossed.err.toStdString();
  const Result held =
      run({"report", s->log, "--out", s->dir.filePath("r2"), "--fail-if", "rms_position_error_m>10"});
  EXPECT_EQ(held.code, 0) << held.err.toStdString();
  const Result bad = run({"report", s->log, "--out", s->dir.filePath("r3"), "--fail-if", "nonsense"});
  expect_one_line_exit_2(bad, "--fail-if");
}

TEST(ReportCli, UnreadableAndNonMcapFilesExit2WithOneLine) {
  QTemporaryDir dir;
  const QString text = dir.filePath("not.mcap");
  QFile f(text);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write("this is not an MCAP file\n");
  f.close();
  expect_one_line_exit_2(run({"report", text, "--out", dir.filePath("o")}), "not.mcap");
  expect_one_line_exit_2(run({"report", dir.filePath("missing.mcap"), "--out", dir.filePath("o")}),
                         "missing.mcap");
  expect_one_line_exit_2(run({"export", text, "--csv", dir.filePath("o.csv")}), "not.mcap");
  EXPECT_FALSE(QFileInfo::exists(dir.filePath("o.csv")));
}

TEST(ExportCli, CsvIsByteIdenticalToSimulateCsv) {
  const auto s = simulated_log();
  const QString out = s->dir.filePath("export.csv");
  const Result r = run({"export", s->log, "--csv", out});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_EQ(read_all(out), read_all(s->csv));
}

TEST(ReportCli, ACutLogStillReportsWhatItHolds) {
  const auto s = simulated_log();
  QByteArray bytes = read_all(s->log);
  const QString cut = s->dir.filePath("cut.mcap");
  QFile f(cut);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write(bytes.left(bytes.size() / 2 + 7));  // a killed process: cut in the middle of a record
  f.close();
  const Result r = run({"report", cut, "--out", s->dir.filePath("cut-report")});
  EXPECT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_TRUE(QFileInfo::exists(s->dir.filePath("cut-report/report.html")));
}
