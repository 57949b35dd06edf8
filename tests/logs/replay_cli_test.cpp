// `trackstation replay` as a user runs it (QProcess): the CSV of a run log equals `export --csv`,
// --from/--to select, --speed paces and is bounded, bad files are refused with one line.
#include <gtest/gtest.h>

#include <QFile>
#include <QFileInfo>
#include <QTemporaryDir>

#include "trackstation/test_support/test_support.hpp"

namespace {

using Result = ts::test_support::ProcessResult;

Result run(const QStringList& args) {
  return ts::test_support::run_process(QStringLiteral(TS_TRACKSTATION_EXE), args, 300000);
}

QByteArray read_all(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

/// One simulate log and one run --simulated log for the whole suite, by the real executable.
class Replay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new QTemporaryDir();
    const QString square = QStringLiteral(TS_RESOURCES_DIR "/trajectories/paper_square.json");
    const Result a =
        run({"simulate", square, "--plant", "robot", "--seed", "3", "--quiet", "--log", sim_log()});
    ASSERT_EQ(a.code, 0) << a.err.toStdString();
    const Result b =
        run({"run", "--simulated", "--trajectory", square, "--seed", "2", "--quiet", "--log", run_log()});
    ASSERT_EQ(b.code, 0) << b.err.toStdString();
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

TEST_F(Replay, CliCsvOfARunLogIsExportsCsvAndFromToSelects) {
  const Result e = run({"export", run_log(), "--csv", path("export.csv"), "--quiet"});
  ASSERT_EQ(e.code, 0) << e.err.toStdString();
  const Result r = run({"replay", run_log(), "--csv", path("replay.csv"), "--report", path("report")});
  ASSERT_EQ(r.code, 0) << r.err.toStdString();
  EXPECT_EQ(read_all(path("replay.csv")), read_all(path("export.csv")));
  EXPECT_TRUE(QFileInfo::exists(path("report/metrics.json")));
  EXPECT_TRUE(r.out.contains("801 samples decoded from")) << r.out.toStdString();
  EXPECT_TRUE(r.out.contains("0 CRC errors")) << r.out.toStdString();

  const Result w = run({"replay", sim_log(), "--from", "10", "--to", "20", "--csv", path("window.csv")});
  ASSERT_EQ(w.code, 0) << w.err.toStdString();
  const QList<QByteArray> lines = read_all(path("window.csv")).trimmed().split('\n');
  ASSERT_EQ(lines.size(), 1 + 101);  // header, t = 10.0 .. 20.0
  EXPECT_TRUE(lines[1].startsWith("10,")) << lines[1].toStdString();
  EXPECT_TRUE(lines.back().startsWith("20,")) << lines.back().toStdString();

  const Result paced = run({"replay", run_log(), "--speed", "10", "--quiet"});  // 27 ms of wall clock
  EXPECT_EQ(paced.code, 0) << paced.err.toStdString();
  const Result both = run({"replay", run_log(), "--speed", "2", "--fast"});
  EXPECT_EQ(both.code, 2);
}

TEST_F(Replay, CliSpeedOutsideTenthToTenIsRefused) {
  const Result r = run({"replay", sim_log(), "--speed", "11"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.err.contains("0.1..10")) << r.err.toStdString();
}

TEST_F(Replay, CliRefusesBadFilesWithOneLine) {
  const QString text = path("not.mcap");
  {
    QFile f(text);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write("hello\n");
  }
  for (const QString& bad : {text, path("missing.mcap")}) {
    const Result r = run({"replay", bad, "--csv", path("bad.csv")});
    EXPECT_EQ(r.code, 2) << r.err.toStdString();
    EXPECT_EQ(r.err.count('\n'), 1) << r.err.toStdString();
    EXPECT_TRUE(r.err.contains(QFileInfo(bad).fileName())) << r.err.toStdString();
  }
  EXPECT_FALSE(QFileInfo::exists(path("bad.csv")));
}

}  // namespace
