// The Session over the InProcessTransport: the real bridge and robot firmware on the host HAL with
// a simulated radio and core's robot plant, on the simulator's clock (as fast as possible).
#include <cstdio>
#include <functional>

#include <gtest/gtest.h>
#include <QCoreApplication>

#include "trackstation/link/station/run_procedure.hpp"
#include "trackstation/link/station/session.hpp"
#include "trackstation/station/in_process_transport.hpp"
#include "trackstation/test_support/test_support.hpp"

namespace ts::link::station {
namespace {

using ts::station::InProcessConfig;
using ts::station::InProcessTransport;

using test_support::wait_until;

InProcessConfig fast() {
  InProcessConfig c;
  c.speed = 0;  // as fast as possible
  return c;
}

/// The test moves simulated time itself, one 5 ms step at a time, until `done` (or `max_ms`).
InProcessConfig stepped() {
  InProcessConfig c;
  c.use_timer = false;
  return c;
}
bool step_until(InProcessTransport& t, const std::function<bool()>& done, std::uint64_t max_ms = 120000) {
  const std::uint64_t end = t.now_ms() + max_ms;
  while (!done()) {
    if (t.now_ms() >= end) return false;
    t.step();
  }
  return true;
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
  EXPECT_TRUE(session.stats().bridge.hello);  // the bridge answered the broadcast Hello
  // A few simulated seconds: heartbeats keep the link up and the bridge reports its LinkStats.
  const std::uint64_t t0 = session.now_ms();
  ASSERT_TRUE(wait_until([&] { return session.now_ms() > t0 + 3000; }));
  EXPECT_EQ(session.link_state(), LinkState::kUp);
  EXPECT_TRUE(session.stats().bridge_reported);
  EXPECT_EQ(session.stats().rx.crc_errors, 0u);
}

/// A straight line at 0.1 m/s for `seconds`, sampled at 0.1 s, and the paper's fixed gains.
RunPlan straight_plan(double seconds) {
  RunPlan plan;
  plan.sample_time_ms = 100;
  plan.parameters.gain_mode = GainMode::kFixed;
  plan.parameters.gain_a = 0.8f;
  plan.parameters.gain_b = 3.0f;
  plan.parameters.gain_c = 0.8f;
  plan.parameters.sample_time_ms = 100;
  plan.parameters.max_wheel_speed_mmps = 600;
  plan.parameters.max_wheel_accel_mmps2 = 1000;
  const int n = static_cast<int>(seconds * 10) + 1;
  for (int k = 0; k < n; ++k) plan.samples.push_back({0.01f * static_cast<float>(k), 0.f, 0.f, 0.1f, 0.f});
  plan.reconnect_timeout_ms = 5000;
  return plan;
}

/// What a RunProcedure ended with, and what the test counted on the way.
struct Outcome {
  std::optional<bool> ok;
  QString reason;
  std::vector<QString> details;
  std::size_t telemetry = 0;

  /// Keeps `run`'s done(ok, reason) here.
  void watch(RunProcedure& run) {
    QObject::connect(&run, &RunProcedure::done, [this](bool succeeded, const QString& why) {
      ok = succeeded;
      reason = why;
    });
  }
  /// Counts the telemetry samples `session` delivers.
  void count_telemetry(Session& session) {
    QObject::connect(&session, &Session::telemetry, [this](const TelemetrySample&) { ++telemetry; });
  }
};

/// Begins `run` on the stepped transport `t`, steps until it runs (or has ended), then `ms` of
/// simulated time more; `running_at_ms` is when it was seen running. Fails naming the step.
::testing::AssertionResult begin_and_step(InProcessTransport& t, RunProcedure& run, const Outcome& o,
                                          std::uint64_t ms, std::uint64_t& running_at_ms) {
  if (!run.begin()) return ::testing::AssertionFailure() << "begin() refused";
  if (!step_until(t, [&] { return run.phase() == RunPhase::kRunning || o.ok; }))
    return ::testing::AssertionFailure() << "the run did not start within 120 s";
  running_at_ms = t.now_ms();
  if (!step_until(t, [&] { return t.now_ms() > running_at_ms + ms; }))
    return ::testing::AssertionFailure() << "simulated time stood still";
  return ::testing::AssertionSuccess();
}

/// A Session on the stepped transport with a run of straight_plan(seconds) on it: its outcome
/// watched, and the Session's last reconnected(text) kept.
struct SteppedRun {
  explicit SteppedRun(double seconds) : run(session, straight_plan(seconds)) {
    o.watch(run);
    QObject::connect(&session, &Session::reconnected, [this](const QString& text) { recovered = text; });
  }
  /// begin_and_step() on this run; running_at_ms is when it was seen running.
  ::testing::AssertionResult begin_and_step(std::uint64_t ms) {
    return ::ts::link::station::begin_and_step(transport, run, o, ms, running_at_ms);
  }
  InProcessTransport transport{stepped()};
  Session session{transport};
  RunProcedure run;
  Outcome o;
  QString recovered;
  std::uint64_t running_at_ms = 0;
};

TEST(InProcess, ShortRunToFinished) {
  InProcessTransport transport(fast());
  Session session(transport);
  RunProcedure run(session, straight_plan(3.0));
  Outcome o;
  o.watch(run);
  o.count_telemetry(session);
  ASSERT_TRUE(run.begin());
  ASSERT_TRUE(wait_until([&] { return o.ok.has_value(); }));
  EXPECT_TRUE(*o.ok) << o.reason.toStdString();
  EXPECT_EQ(run.phase(), RunPhase::kFinished);
  EXPECT_EQ(session.robot_state(), RobotState::kFinished);
  EXPECT_EQ(o.telemetry, 31u);
  ASSERT_TRUE(transport.system());
  EXPECT_NEAR(transport.system()->true_pose().x_m, 0.3, 0.05);
}

TEST(InProcess, HoldAfterUploadWaitsForStart) {
  // The GUI's separate Upload and Start: kReady after the verified upload, nothing runs
  // until start().
  InProcessTransport transport(fast());
  Session session(transport);
  RunPlan plan = straight_plan(3.0);
  plan.hold_after_upload = true;
  RunProcedure run(session, plan);
  Outcome o;
  o.watch(run);
  o.count_telemetry(session);
  EXPECT_FALSE(run.start());  // nothing uploaded yet
  ASSERT_TRUE(run.begin());
  ASSERT_TRUE(wait_until([&] { return run.phase() == RunPhase::kReady || o.ok.has_value(); }));
  ASSERT_EQ(run.phase(), RunPhase::kReady) << o.reason.toStdString();
  transport.step(400);  // 2 s of robot time: still holding, the robot loaded and at rest
  EXPECT_EQ(run.phase(), RunPhase::kReady);
  EXPECT_EQ(o.telemetry, 0u);
  EXPECT_EQ(session.robot_state(), RobotState::kLoaded);
  ASSERT_TRUE(run.start());
  ASSERT_TRUE(wait_until([&] { return o.ok.has_value(); }));
  EXPECT_TRUE(*o.ok) << o.reason.toStdString();
  EXPECT_EQ(o.telemetry, 31u);
}

TEST(InProcess, ParameterMismatchFailsTheRun) {
  InProcessTransport transport(fast());
  Session session(transport);
  RunPlan plan = straight_plan(1.0);
  plan.parameters.sample_time_ms = 0;  // the robot refuses it and reads back what it has
  RunProcedure run(session, plan);
  Outcome o;
  o.watch(run);
  ASSERT_TRUE(run.begin());
  ASSERT_TRUE(wait_until([&] { return o.ok.has_value(); }));
  EXPECT_FALSE(*o.ok);
  EXPECT_TRUE(o.reason.startsWith("parameters not read back equal: sample_time_ms sent 0 read"))
      << o.reason.toStdString();
}

TEST(InProcess, UnplugLongerThanTheFailsafeIsReportedTruthfully) {
  SteppedRun r(20.0);
  ASSERT_TRUE(r.begin_and_step(2000));
  r.transport.unplug();
  EXPECT_EQ(r.session.link_state(), LinkState::kLost);
  ASSERT_TRUE(step_until(r.transport,
                         [&] { return r.session.now_ms() > r.running_at_ms + 4000; }));  // 2 s away: failsafe
  r.transport.replug();
  ASSERT_TRUE(step_until(r.transport, [&] { return r.o.ok.has_value(); }));
  EXPECT_FALSE(*r.o.ok);
  // Either the robot tells its state after the reconnect (a Status) or the station says it does not
  // know and then finds the robot silent; it never claims the run is going on.
  if (r.recovered.startsWith("reconnected; robot state aborted")) {
    EXPECT_TRUE(r.o.reason.contains("heartbeat timeout")) << r.o.reason.toStdString();
  } else {
    EXPECT_EQ(r.recovered.toStdString(),
              "reconnected; robot state unknown (no Status or telemetry since; last known running)");
    EXPECT_TRUE(r.o.reason.startsWith("the robot is not running: no telemetry for 3"))
        << r.o.reason.toStdString();
  }
  // The robot is at rest (within the plant's noise).
  EXPECT_NEAR(r.transport.system()->wheel_speeds().left_mps, 0.0, 1e-3);
  EXPECT_NEAR(r.transport.system()->wheel_speeds().right_mps, 0.0, 1e-3);
}

TEST(InProcess, ARobotThatRestartsMidRunEndsTheRunWithItsBootIds) {
  SteppedRun r(20.0);
  ASSERT_TRUE(r.begin_and_step(1000));
  const std::uint32_t before = r.transport.system()->robot().boot_id();
  r.transport.system()->restart_robot();  // its boot Hello comes 10 ms later: the restart is seen at once
  ASSERT_TRUE(step_until(
      r.transport, [&] { return r.o.ok.has_value(); }, 100));
  EXPECT_FALSE(*r.o.ok);
  char expected[64];
  std::snprintf(expected, sizeof expected, "robot restarted (boot id 0x%08x -> 0x%08x)", before,
                r.transport.system()->robot().boot_id());
  EXPECT_EQ(r.o.reason.toStdString(), expected);
  // The station takes the restarted robot back.
  ASSERT_TRUE(step_until(
      r.transport, [&] { return r.session.link_state() == LinkState::kUp; }, 1000));
  EXPECT_TRUE(r.transport.system()->robot().owner_address().has_value());
}

TEST(InProcess, ShortUnplugIsRiddenThrough) {
  SteppedRun r(5.0);
  ASSERT_TRUE(r.begin_and_step(1000));
  r.transport.unplug();
  ASSERT_TRUE(step_until(r.transport, [&] {
    return r.session.now_ms() > r.running_at_ms + 1200;
  }));  // 0.2 s < the 0.5 s failsafe
  r.transport.replug();
  ASSERT_TRUE(step_until(r.transport, [&] { return r.o.ok.has_value(); }));
  EXPECT_TRUE(*r.o.ok) << r.o.reason.toStdString();
  // The robot answers the Hello after the replug with its Status, before its next telemetry.
  EXPECT_EQ(r.recovered.toStdString(), "reconnected; robot state running");
  EXPECT_EQ(r.session.stats().reconnects, 1u);
}

TEST(InProcess, ARunPreparedRightAfterAnEmergencyStopWaitsForTheRobotToComeToRest) {
  // Regression (the GUI's Start right after Esc): the robot reports "aborted" at once but ramps to
  // rest for a few samples more, and refuses SetParameters and UploadBegin until then. The next
  // run's procedure waits for it instead of failing ("refused by the robot (outcome 3)").
  InProcessTransport transport(stepped());
  Session session(transport);
  Outcome first;
  {
    RunProcedure run(session, straight_plan(20.0));
    first.watch(run);
    std::uint64_t running_at_ms = 0;
    ASSERT_TRUE(begin_and_step(transport, run, first, 2000, running_at_ms));  // 0.1 m/s now
    session.emergency_stop();
    ASSERT_TRUE(step_until(transport, [&] { return first.ok.has_value(); }));
    EXPECT_FALSE(*first.ok);
    EXPECT_TRUE(first.reason.startsWith("robot aborted")) << first.reason.toStdString();
  }
  EXPECT_TRUE(session.robot_stopping());  // its stop-ramp telemetry is still coming

  RunPlan plan = straight_plan(3.0);
  plan.parameters.gain_a = 0.9f;  // other parameters: refused while the robot is stopping
  RunProcedure run(session, plan);
  Outcome o;
  o.watch(run);
  QObject::connect(&run, &RunProcedure::phase_changed,
                   [&](RunPhase, const QString& detail) { o.details.push_back(detail); });
  ASSERT_TRUE(run.begin());
  ASSERT_TRUE(step_until(transport, [&] { return o.ok.has_value(); }));
  EXPECT_TRUE(*o.ok) << o.reason.toStdString();
  EXPECT_FALSE(session.robot_stopping());
  bool waited = false;
  for (const QString& d : o.details) waited |= d.endsWith("waiting for it to come to rest");
  EXPECT_TRUE(waited);
}

TEST(InProcess, AStalledEventLoopPausesTheSimulatedRobotInsteadOfFastForwardingIt) {
  InProcessConfig config;
  config.speed = 1.0;  // real time
  config.timer_interval_ms = 0;
  config.max_steps_per_turn = 10;  // 50 ms of robot time per event-loop turn at most
  std::int64_t wall_ms = 0;        // a fake wall clock: the stall takes no time
  config.wall_clock_ms = [&wall_ms] { return wall_ms; };
  InProcessTransport transport(config);
  ASSERT_TRUE(transport.open());
  QCoreApplication::processEvents();
  const std::uint64_t t0 = transport.now_ms();
  wall_ms += 1000;  // the event loop is stalled for 1 s of wall clock
  for (int i = 0; i < 50; ++i) QCoreApplication::processEvents();
  // Catching up would run the whole second in 50 ms bursts; dropped, the robot moves on by one
  // burst and the one turn's worth of lag kept, and no further while the wall clock stands still.
  EXPECT_GE(transport.now_ms() - t0, 50u);
  EXPECT_LE(transport.now_ms() - t0, 100u);
  transport.close();
}

}  // namespace
}  // namespace ts::link::station
