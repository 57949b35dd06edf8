// Two stations on one robot's radio channel, over trackstation-robot-sim's two ptys (--link and
// --second-link): station A takes the robot through the first bridge and runs the paper square;
// station B on the second bridge cannot take it, cannot stop the run, cannot keep it alive with its
// heartbeats, but stops it with an EmergencyStop; once A is gone and the robot is free, B takes it.
// And `trackstation run` on the second link gives up with the reason while A holds the robot.
//
// Both stations are the station core (link/station/core's StationLink) on the real pty, on the wall
// clock; what a station core would not send (heartbeats before its handshake) is written as raw
// frames. Every wait has a generous timeout; the one time bound asserted is the robot's failsafe
// (its documented behaviour, with a margin of seconds).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "pty_station.hpp"

namespace {

using namespace ts::test_station;

/// B's Hello is refused while A owns the robot: its core says the robot is another station's.
void expect_refused_for_ownership(PtyStation& a, PtyStation& b) {
  ASSERT_TRUE(b.ok());
  ASSERT_TRUE(drive(
      {&a, &b},
      [&] { return b.link().owned_by_another_station() && b.link().stats().ownership_refusals > 0; }, 20000))
      << "B: not refused";
}

// (a) B's Hello is refused and its handshake failure says why; (b) its Stop does not stop A's run,
// which finishes; then A goes away and, the robot free after 3 s of its silence, B takes it.
TEST(TwoStations, SecondStationCannotTakeOrStopTheRunAndTakesTheRobotOnceFree) {
  // 10 x: the square's 80 s take 8 s; a failsafe of 3 s of wall clock keeps this test about
  // ownership on a loaded machine (TwoStations.OtherStationsHeartbeatsDoNotKeepTheRunAlive is the
  // failsafe's).
  ARunningBRefused ab;
  ASSERT_NO_FATAL_FAILURE(ab.start(sim_options(), std::nullopt, expect_refused_for_ownership));
  PtyStation &a = *ab.a, &b = *ab.b;
  EXPECT_NE(b.link().link_state(), lst::LinkState::kUp);
  b.link().stop_run(now_ms());
  // B's handshake fails after 3 s with the reason; A's run goes on.
  ASSERT_TRUE(drive(
      {&a, &b}, [&] { return b.last_event<lst::events::HandshakeFailed>() != nullptr; }, 30000));
  const std::string why = b.last_event<lst::events::HandshakeFailed>()->reason;
  EXPECT_EQ(why.rfind("robot 0 is owned by another station (", 0), 0u) << why;
  EXPECT_NE(why.find("Hello(s) refused); saying Hello again until it is free"), std::string::npos) << why;
  b.link().stop_run(now_ms());  // and once more, later in the run

  // The robot's Status (the telemetry's flags may tell A first).
  ASSERT_NO_FATAL_FAILURE(expect_run_finishes({&a, &b}, a));
  // The robot's frames reached B's bridge too (for A's session address); B's core ignored them.
  const std::uint8_t a_address = a.link().source_address();
  EXPECT_TRUE(drive(
      {&a, &b},
      [&] {
        return std::any_of(b.heard.begin(), b.heard.end(), [&](const HeardStatus& h) {
          return h.destination == a_address && h.status.state == link::RobotState::kFinished;
        });
      },
      10000));
  EXPECT_GT(b.link().stats().for_other_stations, 0u);
  EXPECT_NE(b.link().link_state(), lst::LinkState::kUp);

  a.go_away();
  ASSERT_TRUE(drive(
      {&b}, [&] { return b.link().link_state() == lst::LinkState::kUp; }, 30000))
      << "B did not take the robot after A went away";
  EXPECT_NE(b.link().source_address(), link::address::kStation);
  // A's trajectory is not B's to run: the robot dropped it for its new owner.
  EXPECT_TRUE(drive(
      {&b}, [&] { return b.state() == link::RobotState::kIdle; }, 10000));
}

// (c) A goes silent in the run while B heartbeats (from the unowned address and from another session
// address): the robot's failsafe aborts the run about its timeout after A's last frame; then, the
// robot at rest and free, B takes it.
TEST(TwoStations, OtherStationsHeartbeatsDoNotKeepTheRunAlive) {
  constexpr std::uint64_t kFailsafeMs = 1000;  // of wall clock
  ARunningBRefused ab;
  ASSERT_NO_FATAL_FAILURE(
      ab.start(sim_options(std::to_string(kFailsafeMs)), std::nullopt, expect_refused_for_ownership));
  PtyStation &a = *ab.a, &b = *ab.b;

  const std::uint8_t a_address = a.link().source_address();
  const std::uint8_t other_address =
      a_address == link::address::kSessionLast ? link::address::kSessionFirst : a_address + 1;
  std::uint64_t last_b_heartbeat = 0;
  auto b_heartbeats = [&] {
    const std::uint64_t now = now_ms();
    if (now - last_b_heartbeat < 50) return;
    last_b_heartbeat = now;
    b.send_raw(link::Heartbeat{static_cast<std::uint32_t>(now), 0}, link::address::kStation);
    b.send_raw(link::Heartbeat{static_cast<std::uint32_t>(now), 0}, other_address);
  };
  ASSERT_NO_FATAL_FAILURE(expect_failsafe_aborts_silent_a(a, b, kFailsafeMs, b_heartbeats));

  ASSERT_TRUE(drive(
      {&b}, [&] { return b.link().link_state() == lst::LinkState::kUp; }, 30000, b_heartbeats))
      << "B did not take the robot once it was free";
  EXPECT_TRUE(drive(
      {&b}, [&] { return b.state() == link::RobotState::kIdle; }, 10000, b_heartbeats));
}

// (d) B's EmergencyStop, obeyed from anyone, stops A's run.
TEST(TwoStations, OtherStationsEmergencyStopStopsTheRun) {
  ARunningBRefused ab;
  ASSERT_NO_FATAL_FAILURE(ab.start(sim_options(), std::nullopt, expect_refused_for_ownership));
  PtyStation &a = *ab.a, &b = *ab.b;
  b.link().emergency_stop(now_ms());
  ASSERT_TRUE(drive(
      {&a, &b}, [&] { return a.state() != link::RobotState::kRunning; }, 30000));
  EXPECT_EQ(a.state(), link::RobotState::kAborted);
  // The robot's Status says why (the telemetry's flags may have told A first).
  expect_emergency_stop_obeyed(a, b);
}

// `trackstation run` on the second link while A holds the robot through the first: it gives up
// after its handshake timeout (3 s) with the reason on stderr and exit code 4, within 10 s.
TEST(TwoStations, TrackstationRunGivesUpWithTheReasonWhenTheRobotIsOwned) {
  Sim sim({});  // real time: the robot's 3 s owner release is 3 s of wall clock
  ASSERT_TRUE(sim.up);
  PtyStation a(sim.first, kIdA, 5);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(drive(
      {&a}, [&] { return a.link().link_state() == lst::LinkState::kUp; }, 20000));

  const auto start = Clock::now();
  Child run = ts::test_child::spawn(TS_TRACKSTATION, {"run", "--port", sim.second, "--trajectory",
                                                      TS_RESOURCES_DIR "/trajectories/paper_square.json"});
  std::optional<int> code;
  // A watchdog of 30 s fails a hang; A keeps its robot meanwhile.
  drive(
      {&a}, [&] { return (code = ts::test_child::exited(run.pid)).has_value(); }, 30000);
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (!code) code = ts::test_child::wait_exit(run.pid, 0);  // killed: -2
  const std::string err = ts::test_child::read_all(run.err, 5000);
  const std::string out = ts::test_child::read_all(run.out, 5000);
  ::close(run.out);
  ::close(run.err);
  std::printf("trackstation run ended after %.1f s with %d\n", wall_s, *code);
  ASSERT_NE(*code, -2) << "trackstation run did not end within 30 s";
  EXPECT_EQ(*code, 4) << err << out;
  EXPECT_EQ(err.rfind("trackstation run: no handshake: robot 0 is owned by another station (", 0), 0u) << err;
  EXPECT_NE(err.find("saying Hello again until it is free"), std::string::npos) << err;
  EXPECT_LT(wall_s, 10.0);  // the documented behaviour: the handshake timeout, not a speed figure
  EXPECT_EQ(a.link().link_state(), lst::LinkState::kUp);
}

}  // namespace
