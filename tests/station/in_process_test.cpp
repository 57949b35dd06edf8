// The Session over the InProcessTransport: the real bridge and robot firmware on the host HAL with
// a simulated radio and core's robot plant, on the simulator's clock (as fast as possible).
#include <functional>

#include <gtest/gtest.h>
#include <QCoreApplication>
#include <QDeadlineTimer>

#include "trackstation/link/station/in_process_transport.hpp"
#include "trackstation/link/station/session.hpp"

namespace ts::link::station {
namespace {

/// Runs the event loop until `done` or the wall-clock timeout.
bool wait_until(const std::function<bool()>& done, int timeout_ms = 20000) {
  QDeadlineTimer deadline(timeout_ms);
  while (!done()) {
    if (deadline.hasExpired()) return false;
    QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
  }
  return true;
}

InProcessConfig fast() {
  InProcessConfig c;
  c.speed = 0;  // as fast as possible
  return c;
}

TEST(InProcess, HandshakeWithTheSimulatedRobot) {
  InProcessTransport transport(fast());
  Session session(transport);
  std::optional<Hello> hello;
  QObject::connect(&session, &Session::handshake_done, [&](const Hello& h) { hello = h; });
  ASSERT_TRUE(session.start());
  ASSERT_TRUE(wait_until([&] { return hello.has_value(); }));
  EXPECT_EQ(session.link_state(), LinkState::kUp);
  EXPECT_TRUE(session.stats().robot.rtt_last_ms);
  // A few simulated seconds: heartbeats keep the link up and the bridge reports its LinkStats.
  const std::uint64_t t0 = session.now_ms();
  ASSERT_TRUE(wait_until([&] { return session.now_ms() > t0 + 3000; }));
  EXPECT_EQ(session.link_state(), LinkState::kUp);
  EXPECT_TRUE(session.stats().bridge_reported);
  EXPECT_EQ(session.stats().rx.crc_errors, 0u);
}

}  // namespace
}  // namespace ts::link::station
