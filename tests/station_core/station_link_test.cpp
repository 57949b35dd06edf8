// StationLink against crafted frames and a fake clock: what it writes, the events it reports and
// their order, without Qt or an event loop.
#include <algorithm>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "trackstation/link/upload.hpp"

namespace ts::link::station {
namespace {

using test::count_of;
using test::frame_of;
using test::Harness;
using test::kRobot;
using test::robot_hello;

bool contains(const std::vector<std::string>& lines, const std::string& part) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.find(part) != std::string::npos; });
}

TEST(StationLink, HandshakeSaysHelloToAllAndCompletesOnTheRobotsHello) {
  Harness h;
  h.start();
  EXPECT_EQ(h.link.link_state(), LinkState::kHandshaking);
  auto sent = h.take_sent();
  ASSERT_EQ(sent.size(), 1u);
  ASSERT_TRUE(sent[0].as<Hello>());
  EXPECT_EQ(sent[0].header.destination, address::kBroadcast);

  h.now += 25;
  h.feed(frame_of(robot_hello(), kRobot, 0));
  const auto done = h.of<events::HandshakeDone>();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].robot.firmware_major, 1);
  EXPECT_EQ(h.link.link_state(), LinkState::kUp);
  ASSERT_TRUE(h.link.stats().robot.rtt_last_ms);
  EXPECT_DOUBLE_EQ(*h.link.stats().robot.rtt_last_ms, 25.0);
  // The link is up before the handshake is reported, and a heartbeat follows the Hello at once.
  ASSERT_GE(h.events.size(), 3u);
  EXPECT_TRUE(std::holds_alternative<events::LinkStateChanged>(h.events[h.events.size() - 2]));
  EXPECT_TRUE(std::holds_alternative<events::HandshakeDone>(h.events.back()));
  EXPECT_EQ(h.lines().back(), "link up: robot 0 said Hello (protocol 2, firmware 1.0.0)");
  sent = h.take_sent();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_TRUE(sent[0].as<Heartbeat>());

  // Heartbeats at 5 Hz of the fed clock.
  h.run_for(1000);
  sent = h.take_sent();
  EXPECT_EQ(count_of<Heartbeat>(sent), 5u);
  EXPECT_EQ(count_of<Hello>(sent), 0u);
}

TEST(StationLink, HandshakeRetriesEvery500MsAndFailsOnceAfterThreeSeconds) {
  Harness h;
  h.start();
  h.run_for(2900);
  EXPECT_TRUE(h.of<events::HandshakeFailed>().empty());
  h.run_for(2000);
  const auto failed = h.of<events::HandshakeFailed>();
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].reason, "no Hello from robot 0 within 3 s (fake)");
  const auto sent = h.take_sent();
  EXPECT_EQ(count_of<Hello>(sent), 10u);  // at 0, 500, ..., 4500 ms
  EXPECT_EQ(count_of<Heartbeat>(sent), 0u);
}

TEST(StationLink, HellosWithTheSameBootIdAreTheSameRobotAnotherBootIdIsARestart) {
  Harness h;
  h.start();
  h.run_for(1100);  // three Hellos
  h.feed(frame_of(robot_hello(), kRobot, h.robot_seq++));
  for (int i = 0; i < 3; ++i) {  // late answers to the retries
    h.run_for(100);
    h.feed(frame_of(robot_hello(), kRobot, h.robot_seq++));
  }
  // The robot's boot Hello arriving after its answer (it crossed our first Hello): the same boot id.
  h.feed(frame_of(test::boot_hello(), kRobot, h.robot_seq++, address::kStation));
  h.run_for(5000);
  h.feed(frame_of(robot_hello(), kRobot, h.robot_seq++));  // long after: still the same robot run
  EXPECT_TRUE(h.of<events::RobotRestarted>().empty());
  EXPECT_EQ(h.link.source_address(), test::kSession);
  EXPECT_EQ(h.link.link_state(), LinkState::kUp);
  EXPECT_EQ(h.link.robot_boot_id(), test::kBootId);
  h.take_sent();
  // Its boot Hello with another boot id: it restarted and owns nobody, so the station says Hello
  // again from the unassigned address.
  h.feed(frame_of(test::boot_hello(0xB0070002u), kRobot, 0, address::kStation));
  const auto restarts = h.of<events::RobotRestarted>();
  ASSERT_EQ(restarts.size(), 1u);
  EXPECT_EQ(restarts[0].old_boot_id, test::kBootId);
  EXPECT_EQ(restarts[0].new_boot_id, 0xB0070002u);
  EXPECT_FALSE(restarts[0].run_aborted);
  EXPECT_EQ(text(restarts[0]), "robot 0 restarted (boot id 0xb0070001 -> 0xb0070002); saying Hello again");
  EXPECT_EQ(h.link.robot_state_source(), StateSource::kNone);
  EXPECT_EQ(h.link.source_address(), address::kStation);
  EXPECT_EQ(h.link.link_state(), LinkState::kHandshaking);
  const auto sent = h.take_sent();
  ASSERT_EQ(count_of<Hello>(sent), 1u);
  EXPECT_EQ(sent[0].header.source, address::kStation);
  EXPECT_EQ(sent[0].as<Hello>()->station_id, test::kStationId);
}

// The timing rule before the boot id took a robot Hello within 3 s of our last Hello for a late
// answer: a robot that restarted that soon, whose boot Hello was lost, was not seen until its
// heartbeat's uptime went back. Its first Hello with the new boot id tells it now.
TEST(StationLink, ARestartWithin3sOfTheLastHelloIsSeenAtTheFirstHelloWithTheNewBootId) {
  Harness h;
  h.start();
  h.run_for(1100);  // three Hellos, the last 100 ms ago
  h.feed(frame_of(robot_hello(), kRobot, h.robot_seq++));
  ASSERT_EQ(h.link.link_state(), LinkState::kUp);
  h.take_sent();
  h.events.clear();
  h.run_for(400);
  // The robot restarts (its boot Hello lost) and answers one of our Hellos: 500 ms after our last.
  h.feed(frame_of(robot_hello(test::kStationId, test::kSession, 0x0000BEEFu), kRobot, 0));
  const auto restarts = h.of<events::RobotRestarted>();
  ASSERT_EQ(restarts.size(), 1u);
  EXPECT_EQ(restarts[0].old_boot_id, test::kBootId);
  EXPECT_EQ(restarts[0].new_boot_id, 0x0000BEEFu);
  // That Hello names us with a session address: it takes us back, the handshake is done again.
  EXPECT_EQ(h.link.link_state(), LinkState::kUp);
  EXPECT_EQ(h.link.source_address(), test::kSession);
  EXPECT_EQ(h.of<events::HandshakeDone>().size(), 1u);
  EXPECT_EQ(h.link.robot_boot_id(), 0x0000BEEFu);
  // A heartbeat's uptime going back is no restart of its own any more (one rule: the boot id).
  h.feed(frame_of(Heartbeat{40'300, 0}, kRobot, 1));
  h.feed(frame_of(Heartbeat{200, 0}, kRobot, 2));
  EXPECT_EQ(h.of<events::RobotRestarted>().size(), 1u);
}

TEST(StationLink, ARestartMidRunAbortsItForgetsTheUploadAndTakesTheRobotBack) {
  Harness h;
  h.handshake();
  // An upload in progress, then (another time) a run: the restart ends both.
  std::vector<TrajectorySampleWire> samples(50);
  ASSERT_TRUE(h.link.upload(samples, 100, h.now));
  ASSERT_NE(h.link.uploader(), nullptr);
  h.link.start_run(0x12345678, 0.f, 0.f, 0.f, h.now);
  TelemetrySample t;
  t.flags = telemetry_flag::kRunning;
  h.feed(frame_of(telemetry_pose(t), kRobot, h.robot_seq++));
  h.feed(frame_of(telemetry_control(t), kRobot, h.robot_seq++));
  ASSERT_EQ(h.link.robot_state(), RobotState::kRunning);
  h.run_for(300);
  h.take_sent();
  h.events.clear();

  h.feed(frame_of(test::boot_hello(0x00C0FFEEu), kRobot, 0, address::kStation));
  const auto restarts = h.of<events::RobotRestarted>();
  ASSERT_EQ(restarts.size(), 1u);
  EXPECT_TRUE(restarts[0].run_aborted);
  EXPECT_EQ(restarts[0].reason(), "robot restarted (boot id 0xb0070001 -> 0x00c0ffee)");
  EXPECT_TRUE(
      contains(h.lines(), "robot 0 restarted (boot id 0xb0070001 -> 0x00c0ffee); the run was aborted"));
  const auto finished = h.of<events::UploadFinished>();
  ASSERT_EQ(finished.size(), 1u);
  EXPECT_FALSE(finished[0].ok);
  EXPECT_EQ(finished[0].reason, "robot restarted (boot id 0xb0070001 -> 0x00c0ffee)");
  EXPECT_EQ(h.link.uploader(), nullptr);  // the upload is forgotten
  EXPECT_FALSE(h.link.robot_state().has_value());
  EXPECT_EQ(h.link.source_address(), address::kStation);
  // Nothing more of the old run is sent: no StartRun, no upload chunks; Hellos to take it back.
  h.run_for(1000);
  const auto sent = h.take_sent();
  EXPECT_EQ(count_of<StartRun>(sent), 0u);
  EXPECT_EQ(count_of<UploadChunk>(sent) + count_of<UploadBegin>(sent), 0u);
  EXPECT_GE(count_of<Hello>(sent), 2u);
  EXPECT_TRUE(h.of<events::StartFailed>().empty());  // the restart is the reason, told once
}

TEST(StationLink, GetStatusIsRetriedUntilAStatusAndTimesOut) {
  Harness h;
  h.handshake();
  h.link.request_status(h.now);
  auto sent = h.take_sent();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_TRUE(sent[0].as<GetStatus>());
  EXPECT_EQ(sent[0].header.destination, kRobot);
  EXPECT_EQ(sent[0].header.source, test::kSession);
  h.run_for(300);
  EXPECT_EQ(count_of<GetStatus>(h.take_sent()), 1u);  // resent after 300 ms
  h.feed(frame_of(Status{RobotState::kLoaded, 0}, kRobot, h.robot_seq++));
  EXPECT_EQ(h.link.robot_state(), RobotState::kLoaded);
  h.run_for(3000);
  EXPECT_EQ(count_of<GetStatus>(h.take_sent()), 0u);
  EXPECT_TRUE(h.of<events::RequestUnconfirmed>().empty());

  h.link.request_status(h.now);
  h.run_for(3100);
  const auto unanswered = h.of<events::RequestUnconfirmed>();
  ASSERT_EQ(unanswered.size(), 1u);
  EXPECT_EQ(unanswered[0].request, MessageType::kGetStatus);
  EXPECT_TRUE(contains(h.lines(), "GetStatus not answered by the robot"));
}

TEST(StationLink, ParametersAreRetriedComparedAndTimedOut) {
  Harness h;
  h.handshake();
  ParameterValues v;
  v.gain_mode = GainMode::kScheduled;
  v.gain_a = 0.2f;
  v.gain_b = 30.0f;
  v.sample_time_ms = 100;
  h.link.set_parameters(v, h.now);
  auto sent = h.take_sent();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].as<SetParameters>()->values, v);
  h.run_for(300);
  EXPECT_EQ(count_of<SetParameters>(h.take_sent()), 1u);  // resent after 300 ms
  ParameterValues robot = v;
  robot.gain_b = 29.5f;
  robot.sample_time_ms = 50;
  h.feed(frame_of(Parameters{robot}, kRobot, h.robot_seq++));
  const auto read = h.of<events::ParametersReadBack>();
  ASSERT_EQ(read.size(), 1u);
  EXPECT_FALSE(read[0].equal);
  EXPECT_EQ(read[0].differences, "gain_b sent 30 read 29.5; sample_time_ms sent 100 read 50");
  h.run_for(1000);
  EXPECT_EQ(count_of<SetParameters>(h.take_sent()), 0u);  // answered: no more resends

  h.link.set_parameters(v, h.now);
  h.run_for(3100);
  const auto failed = h.of<events::ParametersFailed>();
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].reason, "no Parameters read-back within 3 s (10 sends)");
}

TEST(StationLink, TelemetryHalvesArePairedAndSetTheRobotState) {
  Harness h;
  h.handshake();
  TelemetrySample s;
  s.x_m = 1.25f;
  s.flags = telemetry_flag::kRunning;
  s.t_ms = 100;
  h.feed(frame_of(telemetry_control(s), kRobot, h.robot_seq++));
  EXPECT_TRUE(h.of<events::TelemetryPaired>().empty());
  h.feed(frame_of(telemetry_pose(s), kRobot, h.robot_seq++));
  const auto got = h.of<events::TelemetryPaired>();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].sample.t_ms, 100u);
  EXPECT_FLOAT_EQ(got[0].sample.x_m, 1.25f);
  EXPECT_EQ(h.link.robot_state(), RobotState::kRunning);
  EXPECT_EQ(h.link.robot_state_source(), StateSource::kTelemetry);
  EXPECT_TRUE(contains(h.lines(), "robot state running (from telemetry flags)"));
  EXPECT_EQ(h.link.stats().telemetry_samples, 1u);
}

TEST(StationLink, LinkLostOnSilenceRestoredByTheNextFrameWithTheRobotsState) {
  Harness h;
  h.handshake();
  h.run_for(1020);
  ASSERT_EQ(h.link.link_state(), LinkState::kLost);
  EXPECT_EQ(h.of<events::LinkStateChanged>().back().reason, "no frame from the robot for 1.01 s");
  h.take_sent();
  h.run_for(400);
  EXPECT_GE(count_of<Heartbeat>(h.take_sent()), 2u);  // the robot may still hear us
  // The robot's next frame restores the link; the station asks for the state it missed.
  h.feed(frame_of(Heartbeat{9000, 0}, kRobot, h.robot_seq++));
  EXPECT_EQ(h.link.link_state(), LinkState::kUp);
  EXPECT_EQ(count_of<GetStatus>(h.take_sent()), 1u);
  EXPECT_TRUE(h.of<events::Reconnected>().empty());
  Status st;
  st.state = RobotState::kRunning;
  h.feed(frame_of(st, kRobot, h.robot_seq++));
  const auto back = h.of<events::Reconnected>();
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].description, "link restored; robot state running");
  h.run_for(600);
  EXPECT_EQ(count_of<GetStatus>(h.take_sent()), 0u);  // answered: not sent again
}

TEST(StationLink, NothingIsWrittenWhileTheTransportIsLostAndTheHandshakeStartsAgainWhenBack) {
  Harness h;
  h.handshake();
  const std::uint64_t before = h.link.stats().tx_frames;
  h.link.transport_lost("device gone");
  EXPECT_EQ(h.link.link_state(), LinkState::kLost);
  h.link.stop_run(h.now);  // its sequence number is spent, nothing written
  h.run_for(2000);
  EXPECT_TRUE(h.take_sent().empty());
  EXPECT_EQ(h.link.stats().tx_frames, before);
  EXPECT_TRUE(h.of<events::HandshakeFailed>().empty());  // a reopen is not a failed handshake

  h.link.transport_back(h.now, "fake again");
  const auto sent = h.take_sent();
  ASSERT_EQ(count_of<Hello>(sent), 1u);
  EXPECT_EQ(h.link.stats().reconnects, 1u);
  EXPECT_TRUE(contains(h.lines(), "device back: fake again"));
  h.feed(frame_of(robot_hello(), kRobot, h.robot_seq++));
  EXPECT_TRUE(h.of<events::Reconnected>().empty());  // the state is not known yet: no claim
  h.run_for(1100);
  const auto back = h.of<events::Reconnected>();
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].description, "reconnected; robot state unknown (no Status or telemetry since)");
}

TEST(StationLink, ACommandFromTheSinkIsSentWithTheStateOfItsEvent) {
  // The run procedure sets the parameters when the handshake is done, from inside the event.
  Harness h;
  std::optional<LinkState> state_seen;
  h.on_event = [&](const LinkEvent& e) {
    if (std::holds_alternative<events::HandshakeDone>(e)) {
      state_seen = h.link.link_state();
      h.link.set_parameters(ParameterValues{}, h.now);
    }
  };
  h.start();
  h.take_sent();
  h.feed(frame_of(robot_hello(), kRobot, 0));
  EXPECT_EQ(state_seen, LinkState::kUp);
  const auto sent = h.take_sent();
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_TRUE(sent[0].as<Heartbeat>());
  EXPECT_TRUE(sent[1].as<SetParameters>());
  EXPECT_EQ(static_cast<std::uint8_t>(sent[1].header.sequence - sent[0].header.sequence), 1);
}

TEST(StationLink, StartRunIsRefusedByAStatusWithFaultsAndConfirmedByTelemetry) {
  Harness h;
  h.handshake();
  h.link.start_run(0xDEADBEEF, 0.f, -0.5f, 0.f, h.now);
  EXPECT_EQ(h.take_sent()[0].as<StartRun>()->trajectory_hash, 0xDEADBEEFu);
  Status refused;
  refused.state = RobotState::kLoaded;
  refused.faults = fault::kTrajectoryHash;
  h.feed(frame_of(refused, kRobot, h.robot_seq++));
  const auto failed = h.of<events::StartFailed>();
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].reason, "robot refused the start: state loaded (faults: trajectory hash mismatch)");
  // StatusReceived comes before the refusal.
  const auto status_at = std::find_if(h.events.begin(), h.events.end(), [](const LinkEvent& e) {
    return std::holds_alternative<events::StatusReceived>(e);
  });
  const auto failed_at = std::find_if(h.events.begin(), h.events.end(), [](const LinkEvent& e) {
    return std::holds_alternative<events::StartFailed>(e);
  });
  EXPECT_LT(status_at, failed_at);

  h.link.start_run(0x1234, 0.f, 0.f, 0.f, h.now);
  TelemetrySample s;
  s.flags = telemetry_flag::kRunning;
  h.feed(frame_of(telemetry_pose(s), kRobot, h.robot_seq++));
  EXPECT_EQ(h.of<events::RunStarted>().size(), 1u);
  h.take_sent();
  h.run_for(1000);
  EXPECT_EQ(count_of<StartRun>(h.take_sent()), 0u);
}

TEST(StationLink, UploadAgainstTheRobotsEndCompletesWithTheSameHash) {
  Harness h;
  h.handshake();
  std::vector<TrajectorySampleWire> samples(100);
  for (std::size_t i = 0; i < samples.size(); ++i) samples[i].x_m = 0.01f * static_cast<float>(i);
  const std::uint32_t expected = trajectory_hash(100, samples);
  ASSERT_TRUE(h.link.upload(samples, 100, h.now));
  UploadReceiver receiver;
  for (int round = 0; round < 200 && h.of<events::UploadFinished>().empty(); ++round) {
    for (const auto& s : h.take_sent()) {
      UploadReceiver::Reply reply;
      if (auto b = s.as<UploadBegin>()) reply = receiver.on_begin(*b);
      if (auto c = s.as<UploadChunk>()) reply = receiver.on_chunk(*c);
      if (reply.ack) h.feed(frame_of(*reply.ack, kRobot, h.robot_seq++));
      if (reply.result) h.feed(frame_of(*reply.result, kRobot, h.robot_seq++));
    }
    h.run_for(10);
  }
  const auto finished = h.of<events::UploadFinished>();
  ASSERT_EQ(finished.size(), 1u);
  EXPECT_TRUE(finished[0].ok) << finished[0].reason;
  EXPECT_EQ(finished[0].robot_hash, expected);
  const auto progress = h.of<events::UploadProgress>();
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back().acknowledged, 100);
  EXPECT_EQ(progress.back().total, 100);
  EXPECT_TRUE(h.link.stats().robot.rtt_last_ms);  // UploadBegin -> first UploadAck
}

TEST(StationLink, AnUploadTheRobotRefusesSaysWhy) {
  Harness h;
  h.handshake();
  std::vector<TrajectorySampleWire> samples(10);
  ASSERT_TRUE(h.link.upload(samples, 100, h.now));
  const auto begin = h.take_sent()[0].as<UploadBegin>();
  ASSERT_TRUE(begin);
  UploadResult r;
  r.upload_id = begin->upload_id;
  r.outcome = UploadOutcome::kBadBegin;
  h.feed(frame_of(r, kRobot, h.robot_seq++));
  const auto finished = h.of<events::UploadFinished>();
  ASSERT_EQ(finished.size(), 1u);
  EXPECT_FALSE(finished[0].ok);
  EXPECT_EQ(finished[0].reason, "refused by the robot (outcome " +
                                    std::to_string(static_cast<int>(UploadOutcome::kBadBegin)) +
                                    "): it refuses an upload while it runs or comes to rest");
  EXPECT_FALSE(h.link.upload({}, 100, h.now));
}

TEST(StationLink, AVersion1RobotIsNamedWithBothVersions) {
  Harness h;
  h.start();
  // A version 1 robot's Hello: 9 bytes after a version 1 header.
  const std::array<std::uint8_t, 9> v1_hello{1, 1, 0, 0, 0x03, 0, 0, 0, 0};
  const Header v1{1, MessageType::kHello, kRobot, address::kStation, 0};
  std::array<std::uint8_t, kMaxWireFrameSize> wire{};
  const auto n = encode_frame(v1, v1_hello, wire);
  ASSERT_TRUE(n);
  h.feed(std::vector<std::uint8_t>(wire.begin(), wire.begin() + static_cast<std::ptrdiff_t>(*n)));
  const auto told = h.of<events::VersionMismatch>();
  ASSERT_EQ(told.size(), 1u);
  EXPECT_EQ(told[0].text.rfind("robot speaks protocol 1, station 2: ", 0), 0u) << told[0].text;
  EXPECT_EQ(h.link.stats().rx.bad_version, 1u);
  EXPECT_EQ(h.link.link_state(), LinkState::kHandshaking);
}

TEST(StationLink, AFrameOfAnotherProtocolVersionIsToldOnce) {
  Harness h;
  h.start();
  std::array<std::uint8_t, Hello::kPayloadSize> payload{};
  ASSERT_TRUE(robot_hello().encode(payload));
  const Header newer{static_cast<std::uint8_t>(kProtocolVersion + 1), MessageType::kHello, kRobot,
                     address::kStation, 0};
  std::array<std::uint8_t, kMaxWireFrameSize> wire{};
  const auto n = encode_frame(newer, payload, wire);
  ASSERT_TRUE(n);
  const std::vector<std::uint8_t> frame(wire.begin(), wire.begin() + static_cast<std::ptrdiff_t>(*n));
  h.feed(frame);
  h.feed(frame);
  const auto told = h.of<events::VersionMismatch>();
  ASSERT_EQ(told.size(), 1u);
  EXPECT_EQ(told[0].text, "robot speaks protocol " + std::to_string(kProtocolVersion + 1) + ", station " +
                              std::to_string(kProtocolVersion) + ": 1 frame(s) in protocol version " +
                              std::to_string(kProtocolVersion + 1) +
                              " dropped (the firmware and the station are from different releases)");
  h.run_for(3100);
  const auto failed = h.of<events::HandshakeFailed>();
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_NE(failed[0].reason.find(": 2 frame(s) in protocol version"), std::string::npos) << failed[0].reason;
}

TEST(StationLink, FaultsAreNamed) {
  EXPECT_EQ(fault_names(0), "");
  EXPECT_EQ(fault_names(fault::kHeartbeatTimeout | fault::kEncoder), "heartbeat timeout, encoder");
  EXPECT_EQ(fault_names(0x8000), "unknown 0x8000");
}

TEST(StationLink, TheRobotsAnswerAssignsTheSourceAddressOfEveryFrameFromThenOn) {
  Harness h;
  h.start();
  auto sent = h.take_sent();
  ASSERT_EQ(count_of<Hello>(sent), 1u);
  EXPECT_EQ(sent[0].header.source, address::kStation);
  EXPECT_EQ(sent[0].as<Hello>()->station_id, test::kStationId);
  // The robot's boot Hello (for nobody) does not complete the handshake: it owns nobody yet.
  h.feed(frame_of(test::boot_hello(), kRobot, h.robot_seq++, address::kStation));
  EXPECT_EQ(h.link.link_state(), LinkState::kHandshaking);
  // An answer to another station's Hello is not ours either.
  h.feed(frame_of(test::robot_hello(0x0BADF00Du, 0x07), kRobot, h.robot_seq++, address::kStation));
  EXPECT_EQ(h.link.link_state(), LinkState::kHandshaking);
  h.feed(frame_of(test::robot_hello(test::kStationId, 0x09), kRobot, h.robot_seq++, address::kStation));
  EXPECT_EQ(h.link.link_state(), LinkState::kUp);
  EXPECT_EQ(h.link.source_address(), 0x09);
  h.link.request_parameters(h.now);
  sent = h.take_sent();
  ASSERT_FALSE(sent.empty());
  for (const auto& f : sent) EXPECT_EQ(f.header.source, 0x09) << static_cast<int>(f.header.type);
  // The robot's frames to another session address are another station's: counted, not taken.
  h.feed(frame_of(Status{RobotState::kRunning, 0}, kRobot, h.robot_seq++, 0x03));
  EXPECT_EQ(h.link.stats().for_other_stations, 1u);
  EXPECT_FALSE(h.link.robot_state().has_value());
  h.feed(frame_of(Status{RobotState::kLoaded, 0}, kRobot, h.robot_seq++, 0x09));
  EXPECT_EQ(h.link.robot_state(), RobotState::kLoaded);
}

TEST(StationLink, ARobotOwnedByAnotherStationRefusesUsWeSayWhyAndKeepGreeting) {
  Harness h;
  h.start();
  h.take_sent();
  EXPECT_FALSE(h.link.owned_by_another_station());
  h.now += 12;
  h.feed(frame_of(test::robot_hello(test::kStationId, 0), kRobot, h.robot_seq++, address::kStation));
  EXPECT_EQ(h.link.link_state(), LinkState::kHandshaking);
  EXPECT_TRUE(h.link.owned_by_another_station());
  EXPECT_EQ(h.link.stats().ownership_refusals, 1u);
  EXPECT_EQ(h.link.source_address(), address::kStation);
  const auto states = h.of<events::LinkStateChanged>();
  ASSERT_FALSE(states.empty());
  EXPECT_NE(states.back().reason.find("owned by another station"), std::string::npos) << states.back().reason;
  // Greeting goes on; every refusal is counted, told once.
  for (int i = 0; i < 4; ++i) {
    h.run_for(500);
    EXPECT_EQ(count_of<Hello>(h.take_sent()), 1u);
    h.feed(frame_of(test::robot_hello(test::kStationId, 0), kRobot, h.robot_seq++, address::kStation));
  }
  EXPECT_EQ(h.link.stats().ownership_refusals, 5u);
  EXPECT_EQ(h.of<events::LinkStateChanged>().size(), states.size());
  h.run_for(1000);
  const auto failed = h.of<events::HandshakeFailed>();
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].reason,
            "robot 0 is owned by another station (5 Hello(s) refused); saying Hello again until it is free");
  EXPECT_EQ(h.link.ownership_refusal(), failed[0].reason);
  EXPECT_TRUE(h.link.owned_by_another_station());
  // Once the owner's silence frees the robot, our next Hello takes it.
  h.run_for(500);
  h.feed(frame_of(test::robot_hello(), kRobot, h.robot_seq++, address::kStation));
  EXPECT_EQ(h.link.link_state(), LinkState::kUp);
  EXPECT_EQ(h.link.source_address(), test::kSession);
  EXPECT_FALSE(h.link.owned_by_another_station());
}

TEST(StationLink, AHeartbeatToNoSessionAfterTheHandshakeMeansTheRobotFreedUs) {
  Harness h;
  h.handshake();
  EXPECT_EQ(h.link.source_address(), test::kSession);
  h.feed(frame_of(Heartbeat{5000, 0}, kRobot, h.robot_seq++, address::kStation));
  EXPECT_EQ(h.link.source_address(), address::kStation);
  EXPECT_EQ(h.link.link_state(), LinkState::kHandshaking);
  const auto sent = h.take_sent();
  ASSERT_EQ(count_of<Hello>(sent), 1u);
}

}  // namespace
}  // namespace ts::link::station
