#pragma once
// Fixtures shared by the test executables: an executable run to its end (the CLI contract tests),
// a raw pseudo-terminal pair (the serial-port and GUI tests), the event loop run until a condition
// holds, and the repository's resources directory.
//
// Thread: the test's main thread. Times: wall clock, with generous timeouts (machines are shared);
// nothing here asserts on time.

#include <functional>

#include <QByteArray>
#include <QList>
#include <QPair>
#include <QString>
#include <QStringList>

namespace ts::test_support {

/// An executable's exit code (-1: it crashed or was killed after the timeout) and its output.
struct ProcessResult {
  int code = -1;
  QString out, err;
};

/// Environment variables (name, value) for run_process, set on top of this process's environment.
using Environment = QList<QPair<QString, QString>>;

/// Runs `exe` with `args` in `working_dir` (empty: this one) with QT_QPA_PLATFORM=offscreen and then
/// `environment` (which may replace it), and waits for its end; after `timeout_ms` it is killed:
/// code -1, err "timed out after N s".
ProcessResult run_process(const QString& exe, const QStringList& args, int timeout_ms = 120000,
                          const QString& working_dir = {}, const Environment& environment = {});

/// `relative` below the repository's resources/ ("trajectories/paper_square.json").
QString resource_path(const QString& relative);
/// resources/trajectories/paper_square.json (Section V's square).
QString paper_square();

/// Runs the event loop (and deferred deletes) until `done` or `timeout_ms` of wall clock; false on
/// the timeout.
bool wait_until(const std::function<bool()>& done, int timeout_ms = 30000);

/// A pty pair: the master fd (non-blocking) and the slave's path, the slave configured raw
/// (cfmakeraw). ok() is false when the system has no pty to give.
struct Pty {
  int master = -1;
  QString slave;
  Pty();
  ~Pty();
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;
  void close();
  bool ok() const { return master >= 0 && !slave.isEmpty(); }
  /// What the other end has written so far (nothing blocks).
  QByteArray read_available();
  bool write(const QByteArray& bytes);
};

}  // namespace ts::test_support
