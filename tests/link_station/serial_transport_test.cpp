// SerialTransport against a real pseudo-terminal made here (posix_openpt): the test holds the master,
// the transport opens the slave through a symlink, as it opens trackstation-robot-sim's --link path.
#include <poll.h>
#include <unistd.h>

#include <functional>

#include <gtest/gtest.h>
#include <QCoreApplication>
#include <QFile>
#include <QTemporaryDir>

#include "trackstation/link/station/serial_transport.hpp"
#include "trackstation/test_support/test_support.hpp"

namespace ts::link::station {
namespace {

using test_support::Pty;
using test_support::wait_until;

bool point_link(const QString& link, const QString& target) {
  QFile::remove(link);
  return QFile::link(target, link);
}

SerialConfig fast_config(const QString& port) {
  SerialConfig c;
  c.port = port;
  c.baud = 115200;
  c.reconnect_poll_ms = 20;
  c.presence_poll_ms = 20;
  return c;
}

TEST(SerialTransport, OpeningAMissingDeviceFails) {
  SerialTransport t(fast_config("/nonexistent/ttyXYZ"));
  EXPECT_FALSE(t.open());
  EXPECT_TRUE(t.error_string().contains("no such device")) << t.error_string().toStdString();
  EXPECT_FALSE(t.is_open());
}

TEST(SerialTransport, BytesBothWaysOverAPty) {
  Pty pty;
  ASSERT_TRUE(pty.ok());
  SerialTransport t(fast_config(pty.slave));
  ASSERT_TRUE(t.open()) << t.error_string().toStdString();
  EXPECT_FALSE(t.identity().vendor_id);  // a pty has no USB identity: matched by path
  EXPECT_EQ(t.description().kind, "serial");

  QByteArray received;
  QObject::connect(&t, &Transport::bytes_received, [&](const QByteArray& b) { received += b; });
  const QByteArray to_station("\x01\x02\x00station", 10);
  ASSERT_TRUE(pty.write(to_station));
  EXPECT_TRUE(wait_until([&] { return received.size() >= to_station.size(); }));
  EXPECT_EQ(received, to_station);

  const QByteArray to_bridge("\x00\xff\x10robot", 8);
  ASSERT_TRUE(t.write(to_bridge));
  QByteArray at_master;
  EXPECT_TRUE(wait_until([&] {
    at_master += pty.read_available();
    return at_master.size() >= to_bridge.size();
  }));
  EXPECT_EQ(at_master, to_bridge);
}

TEST(SerialTransport, PtyGoingAwayIsReportedAndANewPtyAtTheSameLinkIsReattached) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString link = dir.filePath("robot-link");
  auto first = std::make_unique<Pty>();
  ASSERT_TRUE(first->ok());
  ASSERT_TRUE(point_link(link, first->slave));

  SerialTransport t(fast_config(link));
  ASSERT_TRUE(t.open()) << t.error_string().toStdString();
  EXPECT_EQ(t.description().system_location, first->slave);
  QString error;
  int reopened = 0;
  QByteArray received;
  QObject::connect(&t, &Transport::error_occurred, [&](const QString& e) { error = e; });
  QObject::connect(&t, &Transport::reopened, [&] { ++reopened; });
  QObject::connect(&t, &Transport::bytes_received, [&](const QByteArray& b) { received += b; });

  ASSERT_TRUE(first->write("one"));
  ASSERT_TRUE(wait_until([&] { return received == "one"; }));

  // Unplug: the master goes away (trackstation-robot-sim stopped or restarted its pty).
  first->close();
  ASSERT_TRUE(wait_until([&] { return !error.isEmpty(); })) << "no error reported";
  EXPECT_FALSE(t.is_open());
  EXPECT_TRUE(t.reconnecting());
  EXPECT_FALSE(t.write("lost"));

  // Nothing at the link yet: no reattachment.
  QFile::remove(link);
  for (int i = 0; i < 10; ++i) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
    usleep(5000);
  }
  EXPECT_EQ(reopened, 0);

  // Replug: a new pty appears at the same symlink path.
  Pty second;
  ASSERT_TRUE(second.ok());
  ASSERT_TRUE(point_link(link, second.slave));
  ASSERT_TRUE(wait_until([&] { return reopened == 1; })) << "not reattached";
  EXPECT_TRUE(t.is_open());
  EXPECT_FALSE(t.reconnecting());
  EXPECT_EQ(t.description().system_location, second.slave);

  received.clear();
  ASSERT_TRUE(second.write("two"));
  EXPECT_TRUE(wait_until([&] { return received == "two"; }));
  ASSERT_TRUE(t.write("back"));
  QByteArray at_master;
  EXPECT_TRUE(wait_until([&] {
    at_master += second.read_available();
    return at_master == "back";
  }));
}

TEST(SerialTransport, CloseStopsReconnecting) {
  Pty pty;
  ASSERT_TRUE(pty.ok());
  SerialTransport t(fast_config(pty.slave));
  ASSERT_TRUE(t.open());
  bool closed = false;
  QObject::connect(&t, &Transport::closed, [&] { closed = true; });
  t.close();
  EXPECT_TRUE(closed);
  EXPECT_FALSE(t.is_open());
  EXPECT_FALSE(t.reconnecting());
}

}  // namespace
}  // namespace ts::link::station
