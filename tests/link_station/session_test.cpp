// Session against the scripted FakeTransport: the clock is the test's, the session ticks only when
// the test calls tick(), and every frame is built with link/protocol.
#include <gtest/gtest.h>

#include "fake_transport.hpp"
#include "trackstation/link/station/session.hpp"

namespace ts::link::station {
namespace {

using test::count_of;
using test::FakeTransport;
using test::frame_of;

constexpr std::uint8_t kRobot = address::robot(0);

/// The station id the tests give the station, and the session address the robot assigns it.
inline constexpr std::uint32_t kStationId = 0x5EED0001u;
inline constexpr std::uint8_t kSession = address::kSessionFirst;

/// The robot's answer to our Hello (station_id = kStationId: it takes us, at kSession), or with
/// station_id 0 its boot Hello (for nobody).
/// The robot's boot id in the tests' Hellos (another one: the robot restarted).
inline constexpr std::uint32_t kBootId = 0xB0070001u;

Hello robot_hello(std::uint32_t station_id = kStationId, std::uint8_t session = kSession,
                  std::uint32_t boot_id = kBootId) {
  Hello h;
  h.firmware_major = 1;
  h.capabilities = capability::kTelemetry | capability::kTrajectoryUpload;
  h.station_id = station_id;
  h.session_address = station_id == 0 ? 0 : session;
  h.boot_id = boot_id;
  return h;
}
/// The robot's boot Hello.
Hello boot_hello(std::uint32_t boot_id = kBootId) {
  return robot_hello(0, 0, boot_id);
}

SessionConfig manual_config() {
  SessionConfig c;
  c.tick_interval_ms = 0;  // the test ticks
  c.station_id = kStationId;
  return c;
}

class SessionTest : public ::testing::Test {
 protected:
  SessionTest() : session(transport, manual_config()) {}

  /// Advances the fake clock in 10 ms ticks.
  void run_for(std::uint64_t ms) {
    for (std::uint64_t t = 0; t < ms; t += 10) {
      transport.now += 10;
      session.tick();
    }
  }
  void handshake() {
    ASSERT_TRUE(session.start());
    transport.take_sent();
    transport.now += 12;
    transport.feed(frame_of(robot_hello(), kRobot, robot_seq++));
    ASSERT_EQ(session.link_state(), LinkState::kUp);
    transport.take_sent();  // the first heartbeat
  }

  FakeTransport transport;
  Session session;
  std::uint8_t robot_seq = 0;
};

TEST_F(SessionTest, HandshakeSendsHelloAndCompletesOnTheRobotsHello) {
  std::optional<Hello> got;
  QObject::connect(&session, &Session::handshake_done, [&](const Hello& h) { got = h; });
  ASSERT_TRUE(session.start());
  EXPECT_EQ(session.link_state(), LinkState::kHandshaking);
  auto sent = transport.take_sent();
  ASSERT_EQ(sent.size(), 1u);
  ASSERT_TRUE(sent[0].as<Hello>());
  EXPECT_EQ(sent[0].header.source, address::kStation);
  EXPECT_EQ(sent[0].header.destination, address::kBroadcast);  // the bridge answers too

  transport.now += 25;
  transport.feed(frame_of(robot_hello(), kRobot, 0));
  ASSERT_TRUE(got);
  EXPECT_EQ(got->firmware_major, 1);
  EXPECT_EQ(session.link_state(), LinkState::kUp);
  ASSERT_TRUE(session.stats().robot.rtt_last_ms);
  EXPECT_DOUBLE_EQ(*session.stats().robot.rtt_last_ms, 25.0);
  ASSERT_TRUE(session.stats().robot.hello);
  EXPECT_FALSE(session.stats().bridge.hello);
  Hello bridge;
  bridge.firmware_minor = 3;
  transport.feed(frame_of(bridge, address::kBridge, 0));
  ASSERT_TRUE(session.stats().bridge.hello);
  EXPECT_EQ(session.stats().bridge.hello->firmware_minor, 3);
  EXPECT_EQ(session.link_state(), LinkState::kUp);

  // Heartbeats at 5 Hz: one right after the handshake, then every 200 ms.
  transport.take_sent();
  run_for(1000);
  sent = transport.take_sent();
  EXPECT_EQ(count_of<Heartbeat>(sent), 5u);
  EXPECT_EQ(count_of<Hello>(sent), 0u);
}

TEST_F(SessionTest, HandshakeRetriesHelloAndFailsAfterTheTimeout) {
  QString failure;
  QObject::connect(&session, &Session::handshake_failed, [&](const QString& why) { failure = why; });
  ASSERT_TRUE(session.start());
  run_for(2900);
  EXPECT_TRUE(failure.isEmpty());
  run_for(200);
  EXPECT_FALSE(failure.isEmpty());
  EXPECT_TRUE(failure.contains("no Hello")) << failure.toStdString();
  const auto sent = transport.take_sent();
  EXPECT_GE(count_of<Hello>(sent), 6u);  // every 500 ms
  EXPECT_EQ(count_of<Heartbeat>(sent), 0u);
}

TEST_F(SessionTest, LateAnswersToRetriedHellosAreNotARestartButANewBootIdIs) {
  QStringList events;
  QObject::connect(&session, &Session::event, [&](const QString& e) { events << e; });
  QStringList restarted;
  QObject::connect(&session, &Session::robot_restarted,
                   [&](const QString& reason, bool) { restarted << reason; });
  ASSERT_TRUE(session.start());
  run_for(1100);  // the first Hello and two retries, 500 ms apart
  ASSERT_EQ(count_of<Hello>(transport.take_sent()), 3u);
  // The robot's answer completes the handshake, then its answers to our other Hellos arrive late (a
  // slow radio) and its boot Hello too: the same boot id, the same robot, no restart.
  transport.feed(frame_of(robot_hello(), kRobot, robot_seq++));
  ASSERT_EQ(session.link_state(), LinkState::kUp);
  for (int i = 0; i < 3; ++i) {
    run_for(100);
    transport.feed(frame_of(robot_hello(), kRobot, robot_seq++));
  }
  transport.feed(frame_of(boot_hello(), kRobot, robot_seq++, address::kStation));
  const auto restarts = [&] { return events.filter("restarted (boot id").size(); };
  EXPECT_EQ(restarts(), 0) << events.join("\n").toStdString();
  EXPECT_EQ(session.link_state(), LinkState::kUp);

  // Its boot Hello with another boot id: it restarted.
  run_for(200);
  transport.feed(frame_of(boot_hello(0x2222), kRobot, 0, address::kStation));
  EXPECT_EQ(restarts(), 1) << events.join("\n").toStdString();
  ASSERT_EQ(restarted.size(), 1);
  EXPECT_EQ(restarted[0], "robot restarted (boot id 0xb0070001 -> 0x00002222)");
  // Its answer with that boot id takes it back, no second restart.
  transport.feed(frame_of(robot_hello(kStationId, kSession, 0x2222), kRobot, 1));
  EXPECT_EQ(session.link_state(), LinkState::kUp);
  EXPECT_EQ(restarts(), 1) << events.join("\n").toStdString();
}

TEST_F(SessionTest, ARestartWhoseBootHelloWasLostIsToldByItsNextHello) {
  QStringList events;
  QObject::connect(&session, &Session::event, [&](const QString& e) { events << e; });
  ASSERT_TRUE(session.start());
  run_for(600);  // our first Hello and a retry
  transport.feed(frame_of(robot_hello(), kRobot, robot_seq++));
  transport.feed(frame_of(Heartbeat{40'000, 0}, kRobot, robot_seq++));
  run_for(300);
  transport.take_sent();
  // The robot reboots and its boot Hello is lost: its heartbeats go to no session, so the station
  // greets it again, and the answer's boot id tells the restart.
  transport.feed(frame_of(Heartbeat{200, 0}, kRobot, 0, address::kStation));
  const auto restarts = [&] { return events.filter("restarted (boot id").size(); };
  EXPECT_EQ(restarts(), 0) << events.join("\n").toStdString();
  EXPECT_EQ(session.link_state(), LinkState::kHandshaking);
  EXPECT_EQ(count_of<Hello>(transport.take_sent()), 1u);
  transport.feed(frame_of(robot_hello(kStationId, kSession, 0x3333), kRobot, 1, address::kStation));
  ASSERT_EQ(restarts(), 1) << events.join("\n").toStdString();
  EXPECT_TRUE(events.filter("restarted (boot id").front().contains("0xb0070001 -> 0x00003333"))
      << events.join("\n").toStdString();
  EXPECT_EQ(session.link_state(), LinkState::kUp);
  EXPECT_EQ(session.robot_state_source(), StateSource::kNone);
}

TEST_F(SessionTest, FramesOfAnotherProtocolVersionAreToldAndNamedWhenTheHandshakeFails) {
  QStringList events;
  QString failure;
  QObject::connect(&session, &Session::event, [&](const QString& e) { events << e; });
  QObject::connect(&session, &Session::handshake_failed, [&](const QString& why) { failure = why; });
  ASSERT_TRUE(session.start());
  // A robot on a newer protocol: its Hello has a good CRC but version 2 in the header.
  std::array<std::uint8_t, Hello::kPayloadSize> payload{};
  ASSERT_TRUE(robot_hello().encode(payload));
  const Header newer{static_cast<std::uint8_t>(kProtocolVersion + 1), MessageType::kHello, kRobot,
                     address::kStation, 0};
  std::array<std::uint8_t, kMaxWireFrameSize> wire{};
  const auto n = encode_frame(newer, payload, wire);
  ASSERT_TRUE(n);
  const QByteArray frame(reinterpret_cast<const char*>(wire.data()), static_cast<qsizetype>(*n));
  for (int i = 0; i < 3; ++i) {
    transport.feed(frame);
    run_for(500);
  }
  EXPECT_EQ(session.link_state(), LinkState::kHandshaking);
  ASSERT_EQ(events.filter("protocol version").size(), 1) << events.join("\n").toStdString();
  EXPECT_TRUE(events.filter("protocol version")
                  .front()
                  .contains(QStringLiteral("robot speaks protocol %1, station %2: ")
                                .arg(kProtocolVersion + 1)
                                .arg(kProtocolVersion)))
      << events.join("\n").toStdString();
  run_for(2000);
  EXPECT_TRUE(failure.contains("no Hello")) << failure.toStdString();
  EXPECT_TRUE(failure.contains(QStringLiteral("3 frame(s) in protocol version %1").arg(kProtocolVersion + 1)))
      << failure.toStdString();
}

TEST_F(SessionTest, TheStopRampIsOverAtItsAtRestSampleOrAfterThreeQuietPeriods) {
  handshake();
  TelemetrySample s;
  s.flags = telemetry_flag::kEmergencyStop;  // ramping to rest after an emergency stop
  const auto feed = [&](std::uint32_t t_ms) {
    s.t_ms = t_ms;
    transport.feed(frame_of(telemetry_pose(s), kRobot, robot_seq++));
    transport.feed(frame_of(telemetry_control(s), kRobot, robot_seq++));
  };
  feed(100);
  run_for(100);
  feed(200);
  EXPECT_TRUE(session.robot_stopping());
  run_for(10);
  s.flags = telemetry_flag::kEmergencyStop | telemetry_flag::kAtRest;  // the ramp's last sample
  feed(300);
  EXPECT_FALSE(session.robot_stopping());  // at once, not three periods later

  // A robot that does not set the flag: the ramp is over three sample periods after its last sample.
  s.flags = telemetry_flag::kFailsafe;
  feed(400);
  EXPECT_TRUE(session.robot_stopping());
  run_for(290);
  EXPECT_TRUE(session.robot_stopping());
  run_for(20);
  EXPECT_FALSE(session.robot_stopping());
}

TEST_F(SessionTest, StartFailsWhenTheTransportCannotOpen) {
  transport.fail_open = true;
  EXPECT_FALSE(session.start());
  EXPECT_EQ(session.link_state(), LinkState::kClosed);
}

TEST_F(SessionTest, ParametersReadBackEqual) {
  handshake();
  ParameterValues v;
  v.gain_mode = GainMode::kFixed;
  v.gain_a = 0.8f;
  v.gain_b = 3.0f;
  v.gain_c = 0.8f;
  v.sample_time_ms = 100;
  v.max_wheel_speed_mmps = 600;
  v.max_wheel_accel_mmps2 = 1000;
  std::optional<bool> equal;
  QObject::connect(&session, &Session::parameters_read_back,
                   [&](const ParameterValues&, bool e, const QString&) { equal = e; });
  session.set_parameters(v);
  const auto sent = transport.take_sent();
  ASSERT_EQ(sent.size(), 1u);
  const auto set = sent[0].as<SetParameters>();
  ASSERT_TRUE(set);
  EXPECT_EQ(set->values, v);
  transport.feed(frame_of(Parameters{v}, kRobot, robot_seq++));
  ASSERT_TRUE(equal);
  EXPECT_TRUE(*equal);
}

TEST_F(SessionTest, ParametersReadBackMismatchIsDetected) {
  handshake();
  ParameterValues v;
  v.gain_mode = GainMode::kScheduled;
  v.gain_a = 0.2f;
  v.gain_b = 30.0f;
  v.sample_time_ms = 100;
  v.max_wheel_speed_mmps = 600;
  v.max_wheel_accel_mmps2 = 1000;
  ParameterValues robot = v;
  robot.gain_b = 29.5f;
  robot.sample_time_ms = 50;
  std::optional<bool> equal;
  QString diffs;
  QObject::connect(&session, &Session::parameters_read_back,
                   [&](const ParameterValues&, bool e, const QString& d) {
                     equal = e;
                     diffs = d;
                   });
  session.set_parameters(v);
  transport.feed(frame_of(Parameters{robot}, kRobot, robot_seq++));
  ASSERT_TRUE(equal);
  EXPECT_FALSE(*equal);
  EXPECT_TRUE(diffs.contains("gain_b sent 30 read 29.5")) << diffs.toStdString();
  EXPECT_TRUE(diffs.contains("sample_time_ms sent 100 read 50")) << diffs.toStdString();
  EXPECT_FALSE(diffs.contains("gain_a"));
}

TEST_F(SessionTest, SetParametersIsRepeatedAndTimesOut) {
  handshake();
  QString failure;
  QObject::connect(&session, &Session::parameters_failed, [&](const QString& why) { failure = why; });
  session.set_parameters(ParameterValues{});
  run_for(3100);
  EXPECT_GE(count_of<SetParameters>(transport.take_sent()), 9u);
  EXPECT_TRUE(failure.contains("no Parameters")) << failure.toStdString();
}

TEST_F(SessionTest, TelemetryHalvesArePairedByTime) {
  handshake();
  std::vector<TelemetrySample> got;
  QObject::connect(&session, &Session::telemetry, [&](const TelemetrySample& s) { got.push_back(s); });
  TelemetrySample s;
  s.x_m = 1.234f;
  s.y_m = -0.5f;
  s.theta_rad = 0.25f;
  s.ref_x_m = 1.2f;
  s.v_cmd_mps = 0.1f;
  s.omega_cmd_radps = -0.3f;
  s.wheel_left_mps = 0.09f;
  s.wheel_right_mps = 0.11f;
  s.e1_m = 0.01f;
  s.e2_m = -0.02f;
  s.e3_rad = 0.003f;
  s.flags = telemetry_flag::kRunning;

  s.t_ms = 100;
  transport.feed(frame_of(telemetry_pose(s), kRobot, robot_seq++));
  EXPECT_TRUE(got.empty());
  transport.feed(frame_of(telemetry_control(s), kRobot, robot_seq++));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].t_ms, 100u);
  EXPECT_FLOAT_EQ(got[0].x_m, 1.234f);
  EXPECT_FLOAT_EQ(got[0].y_m, -0.5f);
  EXPECT_FLOAT_EQ(got[0].v_cmd_mps, 0.1f);
  EXPECT_FLOAT_EQ(got[0].wheel_right_mps, 0.11f);
  EXPECT_FLOAT_EQ(got[0].e3_rad, 0.003f);
  EXPECT_EQ(got[0].flags, telemetry_flag::kRunning);

  // Control first, then pose; and a lone pose whose control was lost.
  s.t_ms = 200;
  transport.feed(frame_of(telemetry_pose(s), kRobot, robot_seq++));  // its control is lost
  s.t_ms = 300;
  transport.feed(frame_of(telemetry_control(s), kRobot, robot_seq++));
  transport.feed(frame_of(telemetry_pose(s), kRobot, robot_seq++));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].t_ms, 300u);
  for (std::uint32_t t = 400; t <= 2400; t += 100) {
    s.t_ms = t;
    transport.feed(frame_of(telemetry_pose(s), kRobot, robot_seq++));
    transport.feed(frame_of(telemetry_control(s), kRobot, robot_seq++));
  }
  EXPECT_EQ(got.size(), 23u);
  EXPECT_EQ(session.stats().telemetry_samples, 23u);
  EXPECT_EQ(session.stats().telemetry_unpaired, 1u);  // t = 200
  EXPECT_EQ(session.robot_state(), RobotState::kRunning);
  EXPECT_EQ(session.robot_state_source(), StateSource::kTelemetry);
}

TEST_F(SessionTest, LinkLostAfterOneSecondOfSilenceAndRestoredByTheNextFrame) {
  handshake();
  std::vector<LinkState> states;
  QObject::connect(&session, &Session::link_state_changed,
                   [&](LinkState s, const QString&) { states.push_back(s); });
  QString recovered;
  QObject::connect(&session, &Session::reconnected, [&](const QString& t) { recovered = t; });
  run_for(990);
  EXPECT_EQ(session.link_state(), LinkState::kUp);
  run_for(30);
  EXPECT_EQ(session.link_state(), LinkState::kLost);
  EXPECT_EQ(session.stats().link_losses, 1u);
  // Heartbeats continue while the port is open (the robot may hear us even if we do not hear it).
  transport.take_sent();
  run_for(400);
  EXPECT_GE(count_of<Heartbeat>(transport.take_sent()), 2u);

  Status st;
  st.state = RobotState::kRunning;
  transport.feed(frame_of(st, kRobot, robot_seq++));
  EXPECT_EQ(session.link_state(), LinkState::kUp);
  ASSERT_EQ(states.size(), 2u);
  EXPECT_EQ(states[0], LinkState::kLost);
  EXPECT_EQ(states[1], LinkState::kUp);
  EXPECT_EQ(recovered, "link restored; robot state running");
}

TEST_F(SessionTest, ReconnectAfterTheDeviceCameBackReportsTheRobotStateTruthfully) {
  handshake();
  Status running;
  running.state = RobotState::kRunning;
  transport.feed(frame_of(running, kRobot, robot_seq++));
  QString recovered;
  QObject::connect(&session, &Session::reconnected, [&](const QString& t) { recovered = t; });

  transport.fail("device gone");
  EXPECT_EQ(session.link_state(), LinkState::kLost);
  run_for(2000);
  EXPECT_TRUE(transport.take_sent().empty());  // nothing written while closed

  transport.come_back();
  EXPECT_EQ(session.link_state(), LinkState::kHandshaking);
  EXPECT_EQ(count_of<Hello>(transport.take_sent()), 1u);
  EXPECT_EQ(session.stats().reconnects, 1u);
  transport.feed(frame_of(robot_hello(), kRobot, robot_seq++));
  EXPECT_EQ(session.link_state(), LinkState::kUp);
  EXPECT_TRUE(recovered.isEmpty());  // the state is not known yet: no claim
  Status aborted;
  aborted.state = RobotState::kAborted;
  aborted.faults = fault::kHeartbeatTimeout;
  transport.feed(frame_of(aborted, kRobot, robot_seq++));
  EXPECT_EQ(recovered, "reconnected; robot state aborted (faults: heartbeat timeout)");
}

TEST_F(SessionTest, ReconnectWithoutNewsSaysTheStateIsUnknown) {
  handshake();
  Status running;
  running.state = RobotState::kRunning;
  transport.feed(frame_of(running, kRobot, robot_seq++));
  QString recovered;
  QObject::connect(&session, &Session::reconnected, [&](const QString& t) { recovered = t; });
  transport.fail("device gone");
  transport.come_back();
  transport.feed(frame_of(robot_hello(), kRobot, robot_seq++));
  run_for(1100);
  EXPECT_EQ(recovered, "reconnected; robot state unknown (no Status or telemetry since; last known running)");
}

TEST_F(SessionTest, BridgeLinkStatsAreParsed) {
  handshake();
  std::optional<LinkStats> got;
  QObject::connect(&session, &Session::bridge_link_stats, [&](const LinkStats& s) { got = s; });
  LinkStats ls;
  ls.frames_station_to_robot = 123;
  ls.frames_robot_to_station = 4567;
  ls.radio_retries = 89;
  ls.radio_losses = 3;
  transport.feed(frame_of(ls, address::kBridge, 0));
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, ls);
  ASSERT_TRUE(session.stats().bridge_reported);
  EXPECT_EQ(*session.stats().bridge_reported, ls);
  EXPECT_EQ(session.stats().bridge.frames, 1u);
  EXPECT_EQ(session.stats().bridge.bytes,
            static_cast<std::uint64_t>(frame_of(ls, address::kBridge, 0).size()));
  EXPECT_EQ(session.stats().robot.frames, 1u);  // the Hello
}

TEST_F(SessionTest, CrcErrorsAreCountedAndTheNextFrameIsDelivered) {
  handshake();
  Status st;
  st.state = RobotState::kLoaded;
  QByteArray bad = frame_of(st, kRobot, robot_seq++);
  bad[2] = static_cast<char>(bad[2] ^ 0x10);  // one flipped bit inside the COBS block
  std::vector<Status> got;
  QObject::connect(&session, &Session::status_received, [&](const Status& s) { got.push_back(s); });
  transport.feed(bad);
  EXPECT_EQ(session.stats().rx.crc_errors, 1u);
  EXPECT_TRUE(got.empty());
  transport.feed(frame_of(st, kRobot, robot_seq++));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].state, RobotState::kLoaded);
  EXPECT_EQ(session.stats().rx.good_frames, 2u);
}

TEST_F(SessionTest, SequenceGapsCountLossPerNode) {
  handshake();  // robot sequence 0
  Heartbeat hb;
  transport.feed(frame_of(hb, kRobot, 1));
  transport.feed(frame_of(hb, kRobot, 5));  // 2, 3, 4 lost
  transport.feed(frame_of(LinkStats{}, address::kBridge, 10));
  transport.feed(frame_of(LinkStats{}, address::kBridge, 11));
  EXPECT_EQ(session.stats().robot.lost_frames, 3u);
  EXPECT_EQ(session.stats().robot.sequence_gaps, 1u);
  EXPECT_EQ(session.stats().bridge.lost_frames, 0u);
  EXPECT_EQ(session.stats().robot.heartbeats, 2u);
}

TEST_F(SessionTest, HeartbeatEchoGivesTheRoundTrip) {
  handshake();
  run_for(200);
  auto sent = transport.take_sent();  // the next heartbeat
  ASSERT_EQ(sent.size(), 1u);
  const std::uint8_t seq = sent[0].header.sequence;
  transport.now += 40;
  Heartbeat hb;
  hb.last_seen_sequence = seq;
  transport.feed(frame_of(hb, kRobot, robot_seq++));
  ASSERT_TRUE(session.stats().robot.echo_last_ms);
  EXPECT_DOUBLE_EQ(*session.stats().robot.echo_last_ms, 40.0);
}

TEST_F(SessionTest, RatesOverTheWindow) {
  handshake();
  const QByteArray hb = frame_of(Heartbeat{}, kRobot, 1);
  const QByteArray hello = frame_of(robot_hello(), kRobot, 0);
  for (int i = 0; i < 10; ++i) {
    transport.feed(frame_of(Heartbeat{}, kRobot, robot_seq++));
    run_for(100);
  }
  // Over the 1 s window: 10 heartbeats (+ the Hello in the first window, which may fall in).
  EXPECT_NEAR(session.stats().robot.frames_per_s, 10.0, 1.5);
  EXPECT_GE(session.stats().robot.bytes_per_s, 8.5 * hb.size());
  EXPECT_LE(session.stats().robot.bytes_per_s, 11.5 * hb.size() + hello.size());
  EXPECT_GT(session.stats().tx_bytes_per_s, 0.0);
}

TEST_F(SessionTest, StartRunIsConfirmedByStatusOrRefused) {
  handshake();
  bool started = false;
  QString failed;
  QObject::connect(&session, &Session::run_started, [&] { started = true; });
  QObject::connect(&session, &Session::start_failed, [&](const QString& w) { failed = w; });
  session.start_run(0xDEADBEEF, 0.f, -0.5f, 0.f);
  auto sent = transport.take_sent();
  ASSERT_EQ(sent.size(), 1u);
  const auto start = sent[0].as<StartRun>();
  ASSERT_TRUE(start);
  EXPECT_EQ(start->trajectory_hash, 0xDEADBEEFu);
  EXPECT_FLOAT_EQ(start->initial_y_m, -0.5f);

  Status refused;
  refused.state = RobotState::kLoaded;
  refused.faults = fault::kTrajectoryHash;
  transport.feed(frame_of(refused, kRobot, robot_seq++));
  EXPECT_FALSE(started);
  EXPECT_TRUE(failed.contains("trajectory hash mismatch")) << failed.toStdString();

  failed.clear();
  session.start_run(0x1234, 0.f, 0.f, 0.f);
  run_for(350);  // no answer: StartRun again
  EXPECT_EQ(count_of<StartRun>(transport.take_sent()), 2u);
  Status running;
  running.state = RobotState::kRunning;
  transport.feed(frame_of(running, kRobot, robot_seq++));
  EXPECT_TRUE(started);
  EXPECT_TRUE(failed.isEmpty());
  run_for(1000);
  EXPECT_EQ(count_of<StartRun>(transport.take_sent()), 0u);
}

TEST_F(SessionTest, AStopSentFromASlotIsConfirmedByTheStatusThatSignalledIt) {
  // The run procedure stops the robot from inside status_received (the robot aborted while starting):
  // the Stop is sent at once and the very Status being handled confirms it, so it is not repeated.
  handshake();
  session.start_run(0x1234, 0.f, 0.f, 0.f);
  transport.take_sent();
  QStringList order;
  QObject::connect(&session, &Session::status_received, [&](const Status& st) {
    order << QStringLiteral("status");
    if (st.state == RobotState::kAborted) session.stop_run();
  });
  QObject::connect(&session, &Session::start_failed,
                   [&](const QString&) { order << QStringLiteral("start failed"); });
  Status aborted;
  aborted.state = RobotState::kAborted;
  transport.feed(frame_of(aborted, kRobot, robot_seq++));
  EXPECT_EQ(count_of<Stop>(transport.take_sent()), 1u);
  // The Stop cleared the pending StartRun before the Status was looked at for it: no start failure.
  EXPECT_EQ(order, QStringList{QStringLiteral("status")}) << order.join(", ").toStdString();
  run_for(1000);
  EXPECT_EQ(count_of<Stop>(transport.take_sent()), 0u);
  EXPECT_EQ(count_of<StartRun>(transport.take_sent()), 0u);
}

TEST_F(SessionTest, UploadAgainstARobotEndCompletesWithTheSameHash) {
  handshake();
  std::vector<TrajectorySampleWire> samples(100);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples[i].x_m = 0.01f * static_cast<float>(i);
    samples[i].v_mps = 0.1f;
  }
  const std::uint32_t expected = trajectory_hash(100, samples);
  std::optional<bool> ok;
  std::uint32_t robot_hash = 0;
  int progress_calls = 0;
  QObject::connect(&session, &Session::upload_progress, [&](int, int total) {
    ++progress_calls;
    EXPECT_EQ(total, 100);
  });
  QObject::connect(&session, &Session::upload_finished,
                   [&](bool o, std::uint32_t, std::uint32_t r, const QString&) {
                     ok = o;
                     robot_hash = r;
                   });
  ASSERT_TRUE(session.upload(samples, 100));

  UploadReceiver receiver;  // the robot's end, from link/protocol
  for (int round = 0; round < 200 && !ok; ++round) {
    for (const auto& s : transport.take_sent()) {
      UploadReceiver::Reply reply;
      if (auto b = s.as<UploadBegin>()) reply = receiver.on_begin(*b);
      if (auto c = s.as<UploadChunk>()) reply = receiver.on_chunk(*c);
      if (reply.ack) transport.feed(frame_of(*reply.ack, kRobot, robot_seq++));
      if (reply.result) transport.feed(frame_of(*reply.result, kRobot, robot_seq++));
    }
    run_for(10);
  }
  ASSERT_TRUE(ok);
  EXPECT_TRUE(*ok);
  EXPECT_EQ(robot_hash, expected);
  EXPECT_TRUE(receiver.holds(expected));
  EXPECT_GT(progress_calls, 0);
}

TEST(SessionText, FaultsAreNamed) {
  EXPECT_EQ(describe_faults(0), "");
  EXPECT_EQ(describe_faults(fault::kHeartbeatTimeout | fault::kEncoder), "heartbeat timeout, encoder");
  EXPECT_EQ(describe_faults(0x8000), "unknown 0x8000");
}

}  // namespace
}  // namespace ts::link::station
