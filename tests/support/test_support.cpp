#include "trackstation/test_support/test_support.hpp"

#include <fcntl.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <QCoreApplication>
#include <QDeadlineTimer>
#include <QProcess>
#include <QProcessEnvironment>
#include <QThread>

namespace ts::test_support {

ProcessResult run_process(const QString& exe, const QStringList& args, int timeout_ms,
                          const QString& working_dir, const Environment& environment) {
  QProcess p;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("QT_QPA_PLATFORM", "offscreen");
  for (const auto& [name, value] : environment) env.insert(name, value);
  p.setProcessEnvironment(env);
  if (!working_dir.isEmpty()) p.setWorkingDirectory(working_dir);
  p.start(exe, args);
  ProcessResult r;
  if (!p.waitForFinished(timeout_ms)) {
    p.kill();
    p.waitForFinished();
    r.err = "timed out after " + QString::number(timeout_ms / 1000) + " s";
    return r;
  }
  r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
  r.out = QString::fromUtf8(p.readAllStandardOutput());
  r.err = QString::fromUtf8(p.readAllStandardError());
  return r;
}

QString resource_path(const QString& relative) {
  return QStringLiteral(TS_RESOURCES_DIR "/") + relative;
}

QString paper_square() {
  return resource_path(QStringLiteral("trajectories/paper_square.json"));
}

bool wait_until(const std::function<bool()>& done, int timeout_ms) {
  QDeadlineTimer deadline(timeout_ms);
  while (!done()) {
    if (deadline.hasExpired()) return false;
    QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
    QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
    QThread::usleep(2000);
  }
  return true;
}

Pty::Pty() {
  master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) return;
  slave = QString::fromLocal8Bit(ptsname(master));
  const int s = ::open(slave.toLocal8Bit().constData(), O_RDWR | O_NOCTTY);
  if (s >= 0) {
    termios t{};
    tcgetattr(s, &t);
    cfmakeraw(&t);
    tcsetattr(s, TCSANOW, &t);
    ::close(s);
  }
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
}

Pty::~Pty() {
  close();
}

void Pty::close() {
  if (master >= 0) ::close(master);
  master = -1;
}

QByteArray Pty::read_available() {
  QByteArray out;
  char buf[256];
  for (;;) {
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n <= 0) break;
    out.append(buf, static_cast<qsizetype>(n));
  }
  return out;
}

bool Pty::write(const QByteArray& bytes) {
  return ::write(master, bytes.constData(), static_cast<size_t>(bytes.size())) == bytes.size();
}

}  // namespace ts::test_support
