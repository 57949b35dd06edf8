// The robot application with and without a key (docs/firmware.md "Keyed robot", docs/protocol.md
// "Authentication"): sessions, refusals, replays, a second station without the key, run ids in the
// heartbeats, the per-tick verification cap, provisioning over the bench port.
#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "keyed_robot.hpp"
#include "trackstation/core/trajectory.hpp"
#include "wire_samples.hpp"

namespace ts::firmware {
namespace {

using testing::Bench;
using testing::Bytes;
using testing::KeyedStation;
using testing::kRobot;
using testing::test_key;
using Refusal = link::AuthRefusal;

constexpr double kPi = std::numbers::pi;
constexpr std::uint32_t kStationA = 0xA11CE001u;
constexpr std::uint32_t kStationB = 0xB0B00002u;

/// Section V's square: from (0, 0, 0) at 0.1 m/s, +90 deg at 20, 40 and 60 s, 80 s, Ts 0.1 s.
std::vector<link::TrajectorySampleWire> paper_square() {
  core::SegmentPath path{{0, 0, 0},
                         {core::Straight{0.1, 20}, core::HeadingChange{kPi / 2}, core::Straight{0.1, 20},
                          core::HeadingChange{kPi / 2}, core::Straight{0.1, 20}, core::HeadingChange{kPi / 2},
                          core::Straight{0.1, 20}}};
  return testing::wire_samples(core::sample_segments(path, 0.1));
}

/// 20 s straight at 0.1 m/s (201 samples): long enough for the tests that stop a run.
std::vector<link::TrajectorySampleWire> straight() {
  core::SegmentPath path{{0, 0, 0}, {core::Straight{0.1, 20}}};
  return testing::wire_samples(core::sample_segments(path, 0.1));
}

link::StartRun start_for(const std::vector<link::TrajectorySampleWire>& samples) {
  return link::StartRun{link::trajectory_hash(100, samples), 0.0f, -0.5f, 0.0f};
}

/// The last element (a default one, and a failure, when there is none).
template <typename T>
T last_of(const std::vector<T>& v) {
  EXPECT_FALSE(v.empty());
  return v.empty() ? T{} : v.back();
}

std::size_t count(const std::vector<link::AuthRefused>& refusals, Refusal reason) {
  std::size_t n = 0;
  for (const auto& r : refusals) n += r.reason == reason ? 1 : 0;
  return n;
}

/// Connects `station`, uploads `samples` keyed and starts them; returns the StartRun frame sent (its
/// counter is the run id, which the station's heartbeats then name).
Bytes keyed_run(Bench& bench, KeyedStation& station, const std::vector<link::TrajectorySampleWire>& samples) {
  EXPECT_TRUE(station.connect());
  EXPECT_TRUE(station.upload(samples, 100, 1));
  Bytes start = station.send_keyed(start_for(samples));
  station.run = station.counter();
  EXPECT_TRUE(bench.run_until([&] { return station.last_state() == link::RobotState::kRunning; }, 50));
  EXPECT_EQ(bench.robot().run_id(), station.run);
  return start;
}

// ---------------------------------------------------------------------------------------------
// Without a key.

TEST(KeyedRobot, WithoutAKeyTheRobotWorksAsBeforeAndRefusesAKeyedFrameAsNotKeyed) {
  Bench bench(std::nullopt);
  KeyedStation station(bench, kStationA, std::nullopt);
  EXPECT_FALSE(bench.robot().keyed());
  ASSERT_TRUE(station.connect());
  EXPECT_TRUE(station.offers.empty());
  ASSERT_FALSE(station.hellos.empty());
  EXPECT_EQ(station.hellos.back().capabilities & link::capability::kAuthenticated, 0u);
  ASSERT_TRUE(station.upload_plain(straight(), 100, 1));
  station.send_plain(start_for(straight()));
  ASSERT_TRUE(bench.run_until([&] { return station.last_state() == link::RobotState::kRunning; }, 50));

  // A keyed Stop (under some key and nonce) is refused and does nothing.
  const link::KeySchedule other(test_key(9));
  bench.inject(testing::keyed_frame(link::Stop{}, station.address(), 77, 1234, other));
  bench.run_ms(20);
  ASSERT_EQ(station.refusals.size(), 1u);
  EXPECT_EQ(station.refusals[0],
            (link::AuthRefused{Refusal::kNotKeyed, static_cast<std::uint8_t>(link::MessageType::kStop), 77}));
  EXPECT_EQ(bench.counters().frames_unauthenticated, 1u);
  EXPECT_EQ(station.last_state(), link::RobotState::kRunning);
  station.send_plain(link::Stop{});  // unkeyed, as before
  bench.run_ms(20);
  EXPECT_EQ(station.last_state(), link::RobotState::kAborted);
}

// ---------------------------------------------------------------------------------------------
// Sessions.

TEST(KeyedRobot, AnUnkeyedHelloGetsANonceOfferAndAVerifiedClaimTakesTheRobot) {
  Bench bench(test_key(1));
  KeyedStation station(bench, kStationA, test_key(1));
  EXPECT_TRUE(bench.robot().keyed());
  EXPECT_EQ(bench.robot().key_check_value(), link::KeySchedule(test_key(1)).check_value());
  bench.run_ms(5);
  // The boot Hello says the robot holds a key.
  const auto boot = bench.heard_of<link::Hello>();
  ASSERT_EQ(boot.size(), 1u);
  EXPECT_NE(boot[0].as<link::Hello>()->capabilities & link::capability::kAuthenticated, 0u);

  ASSERT_TRUE(station.connect());
  ASSERT_EQ(station.offers.size(), 1u);
  EXPECT_EQ(station.offers[0].station_id, kStationA);
  EXPECT_NE(station.offers[0].nonce, 0u);
  EXPECT_EQ(station.offers[0].boot_id, bench.robot().boot_id());
  ASSERT_EQ(station.hellos.size(), 1u);
  EXPECT_EQ(station.hellos[0].session_address, link::address::kSessionFirst);
  EXPECT_NE(station.hellos[0].capabilities & link::capability::kAuthenticated, 0u);
  EXPECT_TRUE(bench.robot().in_session());
  EXPECT_EQ(bench.robot().owner_address(), link::address::kSessionFirst);
  bench.run_ms(5);
  ASSERT_EQ(station.statuses.size(), 1u);  // the Status follows the Hello, as unkeyed
  EXPECT_EQ(bench.counters().frames_unauthenticated, 0u);

  // Each Hello draws a fresh nonce (the random source, two draws per nonce).
  const std::uint64_t first = station.offers[0].nonce;
  ASSERT_TRUE(station.connect());
  ASSERT_EQ(station.offers.size(), 2u);
  EXPECT_NE(station.offers[1].nonce, first);
  EXPECT_EQ(station.nonce(), station.offers[1].nonce);
}

TEST(KeyedRobot, AVerifiedClaimWhileAnotherStationOwnsTheRobotIsAnsweredRefused) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  KeyedStation b(bench, kStationB, test_key(1));  // holds the key too
  ASSERT_TRUE(a.connect());
  const std::uint32_t refused = bench.counters().hellos_refused;
  EXPECT_FALSE(b.connect());
  ASSERT_EQ(b.offers.size(), 1u);
  ASSERT_EQ(b.hellos.size(), 1u);
  EXPECT_EQ(b.hellos[0].session_address, 0);  // owned by another station
  EXPECT_EQ(bench.counters().hellos_refused, refused + 1);
  EXPECT_EQ(bench.robot().owner_address(), a.address());
  // The pending slot is spent: the same claim again is stale, a's session goes on.
  bench.run_ms(100);
  bench.inject(testing::keyed_frame(link::SessionClaim{kStationB, b.offers[0].nonce}, link::address::kStation,
                                    2, b.offers[0].nonce, b.keys()));
  bench.run_ms(2);
  EXPECT_EQ(last_of(b.refusals).reason, Refusal::kStaleNonce);
  const std::size_t statuses = a.statuses.size();
  a.send_keyed(link::Stop{});
  bench.run_ms(2);
  EXPECT_EQ(a.statuses.size(), statuses + 1);
}

TEST(KeyedRobot, EveryRefusalReasonIsAnsweredAndCounted) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  const link::KeySchedule wrong(test_key(2));
  auto expect_refusal = [&](const Bytes& frame, Refusal reason, const char* what) {
    const std::size_t before = a.refusals.size();
    const std::uint32_t counted = bench.counters().frames_unauthenticated;
    bench.inject(frame);
    bench.run_ms(101);  // past the AuthRefused interval
    ASSERT_EQ(a.refusals.size(), before + 1) << what;
    EXPECT_EQ(last_of(a.refusals).reason, reason) << what;
    EXPECT_EQ(bench.counters().frames_unauthenticated, counted + 1) << what;
  };

  // No session yet: any keyed frame.
  expect_refusal(testing::keyed_frame(link::Stop{}, link::address::kStation, 5, 99, a.keys()),
                 Refusal::kNoSession, "no session");
  EXPECT_EQ(last_of(a.refusals).refused_type, static_cast<std::uint8_t>(link::MessageType::kStop));
  EXPECT_EQ(last_of(a.refusals).counter, 5u);
  // A claim with no nonce pending, then under a nonce that is not the pending one.
  expect_refusal(
      testing::keyed_frame(link::SessionClaim{kStationA, 42}, link::address::kStation, 1, 42, a.keys()),
      Refusal::kStaleNonce, "nothing pending");
  a.send_plain(link::Hello{link::kProtocolVersion, 0, 0, 0, 0, 0, kStationB, 0, 0});  // an offer to someone
  bench.run_ms(2);
  const auto offers = bench.heard_of<link::NonceOffer>();
  ASSERT_EQ(offers.size(), 1u);
  const std::uint64_t pending = offers[0].as<link::NonceOffer>()->nonce;
  expect_refusal(testing::keyed_frame(link::SessionClaim{kStationA, pending + 1}, link::address::kStation, 1,
                                      pending + 1, a.keys()),
                 Refusal::kStaleNonce, "another nonce");
  // The pending nonce with another key.
  expect_refusal(testing::keyed_frame(link::SessionClaim{kStationA, pending}, link::address::kStation, 1,
                                      pending, wrong),
                 Refusal::kBadTag, "claim with another key");
  EXPECT_FALSE(bench.robot().in_session());

  ASSERT_TRUE(a.connect());
  bench.run_ms(101);
  // In the session: each keyed-only type sent unkeyed.
  const auto values = link::ParameterValues{};
  expect_refusal(a.plain(link::Heartbeat{1, 0}), Refusal::kKeyRequired, "unkeyed Heartbeat");
  expect_refusal(a.plain(link::SetParameters{values}), Refusal::kKeyRequired, "unkeyed SetParameters");
  expect_refusal(a.plain(link::UploadBegin{1, 1, 100, 0}), Refusal::kKeyRequired, "unkeyed UploadBegin");
  expect_refusal(a.plain(link::StartRun{0, 0, 0, 0}), Refusal::kKeyRequired, "unkeyed StartRun");
  expect_refusal(a.plain(link::Stop{}), Refusal::kKeyRequired, "unkeyed Stop");
  EXPECT_EQ(last_of(a.refusals).refused_type, static_cast<std::uint8_t>(link::MessageType::kStop));
  EXPECT_EQ(last_of(a.refusals).counter, 0u);  // an unkeyed frame has none
  // A frame accepted, then the same bytes again; then a frame from the owner's address under another key.
  const Bytes stop = a.send_keyed(link::Stop{});
  bench.run_ms(101);
  expect_refusal(stop, Refusal::kStaleCounter, "the same frame again");
  expect_refusal(testing::keyed_frame(link::Stop{}, a.address(), a.counter() + 10, a.nonce(), wrong),
                 Refusal::kBadTag, "another key");
  // The right key and nonce, but a byte of the payload altered: the tag covers it.
  Bytes altered = a.keyed(link::StartRun{1, 0, 0, 0});
  altered[link::kHeaderSize + link::kCounterExtensionSize] ^= 0x01;
  expect_refusal(altered, Refusal::kBadTag, "altered payload");
  EXPECT_EQ(bench.counters().frames_unverified, 0u);
  EXPECT_TRUE(bench.robot().in_session());
}

TEST(KeyedRobot, AuthRefusedGoesToTheRefusedFramesSourceAtMostOncePer100Ms) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  ASSERT_TRUE(a.connect());
  bench.run_ms(200);
  const std::uint32_t counted = bench.counters().frames_unauthenticated;
  for (int i = 0; i < 5; ++i) {
    a.send_plain(link::Stop{});
    bench.run_ms(10);
  }
  EXPECT_EQ(a.refusals.size(), 1u);
  EXPECT_EQ(bench.counters().frames_unauthenticated, counted + 5);
  bench.run_ms(60);  // 100 ms after the first
  a.send_plain(link::Stop{});
  bench.run_ms(2);
  EXPECT_EQ(a.refusals.size(), 2u);

  // To the refused frame's source: one from address 0x33 goes there, not to the owner.
  bench.run_ms(100);
  bench.inject(testing::plain_frame(link::Stop{}, 0x33, 1));
  bench.run_ms(2);
  const auto all = bench.heard_of<link::AuthRefused>();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all.back().header.destination, 0x33);
  EXPECT_EQ(a.refusals.size(), 2u);
}

TEST(KeyedRobot, ARecordedKeyedStartRunReplayedIsRefused) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  const auto samples = straight();
  const Bytes start = keyed_run(bench, a, samples);
  const std::uint32_t run = a.run;
  bench.run_ms(300);
  a.send_keyed(link::Stop{});
  ASSERT_TRUE(bench.run_until([&] { return a.last_state() == link::RobotState::kAborted; }, 50));
  bench.run_ms(1000);  // at rest

  // The same session: its counter is no longer above the last accepted one.
  bench.inject(start);
  bench.run_ms(150);
  ASSERT_FALSE(a.refusals.empty());
  EXPECT_EQ(last_of(a.refusals).reason, Refusal::kStaleCounter);
  EXPECT_EQ(a.last_state(), link::RobotState::kAborted);

  // After a new claim (a new nonce, the counter from 1 again): the counter passes, the tag does not.
  ASSERT_TRUE(a.connect());
  ASSERT_LT(a.counter(), run);
  bench.inject(start);
  bench.run_ms(150);
  EXPECT_EQ(last_of(a.refusals).reason, Refusal::kBadTag);
  EXPECT_EQ(bench.robot().state(), link::RobotState::kAborted);

  // After the robot restarted: no session at all.
  bench.restart();
  bench.run_ms(150);
  bench.inject(start);
  bench.run_ms(150);
  EXPECT_EQ(last_of(a.refusals).reason, Refusal::kNoSession);
  EXPECT_EQ(bench.robot().state(), link::RobotState::kIdle);
}

TEST(KeyedRobot, AnUnkeyedHelloDuringARunningSessionLeavesTheRunAndTheSessionAlone) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  KeyedStation b(bench, kStationB, std::nullopt);
  keyed_run(bench, a, straight());
  const std::uint64_t nonce = a.nonce();
  a.auto_claim = false;  // a's unkeyed Hello below is answered with an offer it leaves unclaimed
  // Another station's Hello and the owner's own unkeyed Hello: each gets a NonceOffer, nothing else.
  b.send_plain(link::Hello{link::kProtocolVersion, 0, 0, 0, 0, 0, kStationB, 0, 0});
  bench.inject(testing::plain_frame(link::Hello{link::kProtocolVersion, 0, 0, 0, 0, 0, kStationA, 0, 0},
                                    a.address(), static_cast<std::uint8_t>(a.counter() + 1)));
  bench.run_ms(5);
  EXPECT_EQ(b.offers.size(), 1u);
  EXPECT_EQ(bench.heard_of<link::NonceOffer>().size(), 3u);  // the claim's and the two new ones
  EXPECT_TRUE(b.hellos.empty());
  // The session's nonce is unchanged (a's keyed heartbeats under it go on verifying), the run goes on.
  EXPECT_EQ(a.nonce(), nonce);
  bench.run_ms(2000);
  EXPECT_EQ(bench.robot().state(), link::RobotState::kRunning);
  EXPECT_TRUE(bench.robot().in_session());
  EXPECT_EQ(bench.robot().owner_address(), a.address());
  EXPECT_EQ(bench.counters().frames_unauthenticated, 0u);
}

TEST(KeyedRobot, ASecondStationWithoutTheKeyCannotCommandOrKeepAliveTheRobotButItsEmergencyStopWorks) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  KeyedStation b(bench, kStationB, test_key(66));  // another key: it can tag frames, wrongly
  const auto samples = straight();
  keyed_run(bench, a, samples);
  const link::ParameterValues before = bench.robot().parameters();

  // b cannot take the robot: its claim under its own offer does not verify.
  EXPECT_FALSE(b.connect());
  EXPECT_EQ(b.offers.size(), 1u);
  EXPECT_TRUE(b.hellos.empty());
  EXPECT_EQ(bench.robot().owner_address(), a.address());

  // From the owner's session address, with counters above a's and the session's nonce (both heard on
  // the air), unkeyed or tagged under its key: parameters, upload, start, stop, heartbeats.
  const std::uint8_t owner = a.address();
  const link::KeySchedule& wrong = b.keys();
  std::uint32_t c = a.counter() + 1000;
  link::ParameterValues slow = before;
  slow.max_wheel_speed_mmps = 100;
  const auto parts = link::split_parameters(slow);
  auto forge_round = [&] {
    bench.inject(testing::keyed_frame(parts[0], owner, ++c, a.nonce(), wrong));
    bench.inject(testing::keyed_frame(parts[1], owner, ++c, a.nonce(), wrong));
    bench.inject(testing::plain_frame(link::SetParameters{slow}, owner, 1));
    bench.run_ms(1);
    bench.inject(testing::keyed_frame(link::KeyedUploadBegin{9, 1, 100, {}}, owner, ++c, a.nonce(), wrong));
    bench.inject(testing::plain_frame(link::UploadBegin{9, 1, 100, 0}, owner, 2));
    bench.run_ms(1);
    bench.inject(testing::keyed_frame(start_for(samples), owner, ++c, a.nonce(), wrong));
    bench.inject(testing::keyed_frame(link::Stop{}, owner, ++c, a.nonce(), wrong));
    bench.run_ms(1);
    bench.inject(testing::plain_frame(link::Stop{}, owner, 3));
    bench.inject(testing::keyed_frame(link::KeyedHeartbeat{1, 0, a.run}, owner, ++c, a.nonce(), wrong));
    bench.inject(testing::plain_frame(link::Heartbeat{1, 0}, owner, 4));
    bench.run_ms(1);
    // And from its own address (frames_refused there).
    bench.inject(testing::keyed_frame(link::KeyedHeartbeat{1, 0, a.run}, link::address::kStation, ++c,
                                      a.nonce(), wrong));
    bench.inject(testing::plain_frame(link::Heartbeat{1, 0}, link::address::kStation, 5));
  };
  const std::uint32_t refused_before = bench.counters().frames_refused;
  for (int i = 0; i < 20; ++i) {
    forge_round();
    bench.run_ms(40);
  }
  EXPECT_EQ(bench.robot().state(), link::RobotState::kRunning);  // neither stopped nor restarted
  EXPECT_EQ(bench.robot().parameters(), before);
  EXPECT_EQ(bench.robot().owner_address(), owner);
  EXPECT_GE(bench.counters().frames_unauthenticated, 20u * 8u);
  EXPECT_GT(bench.counters().frames_refused, refused_before);

  // a falls silent: b's heartbeats (forged, every 40 ms) do not feed the failsafe.
  a.heartbeats = false;
  const std::uint32_t last_owner_beat = a.last_heartbeat_ms();  // sent then, received 1 ms later
  bool aborted = false;
  std::uint32_t aborted_at = 0;
  for (int i = 0; i < 40 && !aborted; ++i) {
    forge_round();
    for (int k = 0; k < 40 && !aborted; ++k) {
      bench.step();
      if (bench.robot().state() == link::RobotState::kAborted) {
        aborted = true;
        aborted_at = bench.now_ms;
      }
    }
  }
  ASSERT_TRUE(aborted);
  EXPECT_EQ(last_of(a.statuses).faults, link::fault::kHeartbeatTimeout);
  EXPECT_GE(aborted_at - last_owner_beat, 1u + 500u);
  EXPECT_LE(aborted_at - last_owner_beat, 1u + 502u);

  // At rest after the failsafe the robot is free: a claims it again (its trajectory is still held) and
  // runs; b's EmergencyStop (unkeyed, from its own address) stops it.
  bench.run_ms(1500);
  EXPECT_FALSE(bench.robot().in_session());
  a.heartbeats = true;
  ASSERT_TRUE(a.connect());
  a.send_keyed(start_for(samples));
  a.run = a.counter();
  ASSERT_TRUE(bench.run_until([&] { return bench.robot().state() == link::RobotState::kRunning; }, 50));
  bench.run_ms(500);
  b.send_plain(link::EmergencyStop{});
  ASSERT_TRUE(bench.run_until([&] { return bench.robot().state() == link::RobotState::kAborted; }, 200));
  EXPECT_EQ(bench.robot().faults(), link::fault::kEmergencyStop);
}

TEST(KeyedRobot, AHeartbeatNamingAnotherRunStopsItAndHeldBackHeartbeatsDoNotRestartIt) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  const auto samples = straight();
  keyed_run(bench, a, samples);
  const std::uint32_t run = a.run;
  // The attacker withholds three of a's heartbeats naming the run (a sends them; they never arrive).
  std::vector<Bytes> held;
  a.heartbeats = false;
  for (int i = 0; i < 3; ++i) held.push_back(a.keyed(link::KeyedHeartbeat{bench.now_ms, 0, run}));
  bench.run_ms(100);
  ASSERT_EQ(bench.robot().state(), link::RobotState::kRunning);
  // a's next heartbeat names no run (a wants it stopped): the run stops as on Stop.
  a.send_keyed(link::KeyedHeartbeat{bench.now_ms, 0, 0});
  ASSERT_TRUE(bench.run_until([&] { return bench.robot().state() == link::RobotState::kAborted; }, 5));
  EXPECT_EQ(bench.robot().faults(), 0);
  a.run = 0;
  a.heartbeats = true;
  // The held-back ones, delivered late: stale, and nothing restarts.
  for (const Bytes& f : held) bench.inject(f);
  bench.run_ms(300);
  EXPECT_EQ(bench.robot().state(), link::RobotState::kAborted);
  EXPECT_GE(count(a.refusals, Refusal::kStaleCounter), 1u);

  // A heartbeat naming an earlier run stops the current one too.
  bench.run_ms(1500);
  a.send_keyed(start_for(samples));
  a.run = a.counter();
  ASSERT_TRUE(bench.run_until([&] { return bench.robot().state() == link::RobotState::kRunning; }, 50));
  bench.run_ms(1000);
  ASSERT_EQ(bench.robot().state(), link::RobotState::kRunning);  // a's heartbeats name it
  a.send_keyed(link::KeyedHeartbeat{bench.now_ms, 0, run});      // the first run's id
  ASSERT_TRUE(bench.run_until([&] { return bench.robot().state() == link::RobotState::kAborted; }, 5));
}

TEST(KeyedRobot, AStartRunResentWhileRunningBecomesTheRunsIdInsteadOfStoppingIt) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  const auto samples = straight();
  keyed_run(bench, a, samples);
  const std::uint32_t first = a.run;
  bench.run_ms(500);
  // The station's confirmation was lost: it sends the same StartRun again, with a new counter, and its
  // heartbeats name that one from now on.
  a.send_keyed(start_for(samples));
  a.run = a.counter();
  ASSERT_NE(a.run, first);
  bench.run_ms(50);
  EXPECT_EQ(bench.robot().run_id(), a.run);
  bench.run_ms(1000);
  EXPECT_EQ(bench.robot().state(), link::RobotState::kRunning);
  // The first run's id no longer names the run.
  a.send_keyed(link::KeyedHeartbeat{bench.now_ms, 0, first});
  ASSERT_TRUE(bench.run_until([&] { return bench.robot().state() == link::RobotState::kAborted; }, 5));
}

TEST(KeyedRobot, AFloodOfBogusKeyedFramesCostsAtMostTwoVerificationsPerTick) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  ASSERT_TRUE(a.connect());
  a.heartbeats = false;
  bench.run_ms(200);
  const link::KeySchedule wrong(test_key(5));
  const auto base = bench.counters();
  // 16 frames in one tick (the most the robot reads per tick), counters above the last, from the owner.
  for (std::uint32_t i = 0; i < 16; ++i)
    bench.inject(testing::keyed_frame(link::Stop{}, a.address(), a.counter() + 100 + i, a.nonce(), wrong));
  bench.step();
  EXPECT_EQ(bench.counters().frames_unauthenticated - base.frames_unauthenticated,
            static_cast<std::uint32_t>(link::kMaxVerificationsPerTick));
  EXPECT_EQ(bench.counters().frames_unverified - base.frames_unverified,
            16u - static_cast<std::uint32_t>(link::kMaxVerificationsPerTick));
  // A good frame behind two bogus ones in a tick is dropped unchecked too; alone in the next tick it passes.
  bench.inject(testing::keyed_frame(link::Stop{}, a.address(), a.counter() + 200, a.nonce(), wrong));
  bench.inject(testing::keyed_frame(link::Stop{}, a.address(), a.counter() + 201, a.nonce(), wrong));
  const Bytes good = a.keyed(link::Stop{});
  bench.inject(good);
  bench.step();
  EXPECT_EQ(bench.counters().frames_unverified - base.frames_unverified, 15u);
  const std::size_t statuses = a.statuses.size();
  a.send_keyed(link::Stop{});  // alone in its tick: checked and accepted
  bench.step();
  EXPECT_EQ(a.statuses.size(), statuses + 1);  // Stop when not running: its Status
}

TEST(KeyedRobot, KeyedSetParametersAppliesPartOneOnlyRightAfterItsPartZero) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  ASSERT_TRUE(a.connect());
  a.heartbeats = false;  // no third keyed frame in a tick (kMaxVerificationsPerTick)
  link::ParameterValues v = bench.robot().parameters();
  v.gain_a = 1.5f;
  v.max_wheel_speed_mmps = 300;
  const auto parts = link::split_parameters(v);
  const link::ParameterValues defaults = bench.robot().parameters();

  // Part 1 alone, then part 0 and part 1 with a keyed frame between them: nothing applied.
  a.send_keyed(parts[1]);
  bench.run_ms(5);
  a.send_keyed(parts[0]);
  bench.run_ms(1);
  a.send_keyed(link::KeyedHeartbeat{1, 0, 0});
  bench.run_ms(1);
  a.send_keyed(parts[1]);
  bench.run_ms(5);
  EXPECT_EQ(bench.counters().frames_unverified, 0u);
  EXPECT_EQ(bench.robot().parameters(), defaults);
  EXPECT_TRUE(a.parameters.empty());
  // Part 0 and part 1 back to back: applied and answered.
  a.set_parameters(v);
  bench.run_ms(5);
  EXPECT_EQ(bench.robot().parameters(), v);
  ASSERT_EQ(a.parameters.size(), 1u);
  EXPECT_EQ(last_of(a.parameters).values, v);
  // Invalid values (as unkeyed: answered with the values in force and kInvalidParameters).
  link::ParameterValues bad = v;
  bad.gain_b = -1.0f;
  a.set_parameters(bad);
  bench.run_ms(5);
  EXPECT_EQ(bench.robot().parameters(), v);
  ASSERT_EQ(a.parameters.size(), 2u);
  EXPECT_EQ(last_of(a.statuses).faults, link::fault::kInvalidParameters);
}

TEST(KeyedRobot, AKeyedStartRunRunsOnlyATrajectoryWhoseDigestVerified) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  ASSERT_TRUE(a.connect());
  const auto samples = straight();
  // One chunk altered in flight: the digest does not match.
  EXPECT_FALSE(a.upload(samples, 100, 1, 17));
  ASSERT_FALSE(a.results.empty());
  EXPECT_EQ(last_of(a.results).outcome, link::UploadOutcome::kDigestMismatch);
  std::vector<link::TrajectorySampleWire> altered = samples;
  altered[17].x_m += 0.25f;
  a.send_keyed(start_for(altered));  // the hash of what the robot holds
  bench.run_ms(5);
  EXPECT_EQ(last_of(a.statuses).faults, link::fault::kTrajectoryHash);
  EXPECT_NE(bench.robot().state(), link::RobotState::kRunning);
  // Intact: loaded and started.
  ASSERT_TRUE(a.upload(samples, 100, 2));
  bench.run_ms(5);
  EXPECT_EQ(a.last_state(), link::RobotState::kLoaded);
  a.send_keyed(start_for(altered));  // a hash the robot does not hold
  bench.run_ms(5);
  EXPECT_EQ(last_of(a.statuses).faults, link::fault::kTrajectoryHash);
  a.send_keyed(start_for(samples));
  a.run = a.counter();
  bench.run_ms(5);
  EXPECT_EQ(bench.robot().state(), link::RobotState::kRunning);
}

TEST(KeyedRobot, ATrajectoryUploadedBeforeTheKeyWasProvisionedIsNotStartedKeyed) {
  Bench bench(std::nullopt);
  KeyedStation a(bench, kStationA, test_key(1));
  const auto samples = straight();
  ASSERT_TRUE(a.connect());
  ASSERT_TRUE(a.upload_plain(samples, 100, 1));  // verified by its CRC hash only
  bench.run_ms(5);
  ASSERT_EQ(a.last_state(), link::RobotState::kLoaded);
  std::array<std::uint8_t, link::kMaxWireFrameSize> wire{};
  const auto n =
      link::encode_message(link::ProvisionKey{test_key(1)}, link::address::kStation, kRobot, 0, wire);
  bench.serial.to_robot.insert(bench.serial.to_robot.end(), wire.begin(),
                               wire.begin() + static_cast<long>(*n));
  bench.run_ms(5);
  ASSERT_TRUE(bench.robot().keyed());
  ASSERT_TRUE(a.connect());  // the same station: its trajectory is still held
  bench.run_ms(5);
  EXPECT_EQ(a.last_state(), link::RobotState::kLoaded);
  a.send_keyed(start_for(samples));
  bench.run_ms(5);
  EXPECT_EQ(bench.robot().state(), link::RobotState::kLoaded);
  EXPECT_EQ(last_of(a.statuses).faults, link::fault::kTrajectoryHash);
}

TEST(KeyedRobot, TheSessionEndsWhenTheOwnerIsReleased) {
  Bench bench(test_key(1));
  KeyedStation a(bench, kStationA, test_key(1));
  KeyedStation b(bench, kStationB, std::nullopt);
  ASSERT_TRUE(a.connect());
  a.heartbeats = false;
  // Unkeyed frames from the owner's address do not keep it: only verified ones do.
  for (int i = 0; i < 31; ++i) {
    a.send_plain(link::GetStatus{});
    if (i == 20) b.send_plain(link::Hello{link::kProtocolVersion, 0, 0, 0, 0, 0, kStationB, 0, 0});
    bench.run_ms(100);
  }
  ASSERT_EQ(b.offers.size(), 1u);  // pending when the owner was released
  EXPECT_FALSE(bench.robot().in_session());
  EXPECT_FALSE(bench.robot().owner_address().has_value());
  // The session's nonce is gone: a's keyed frames are refused; so is a claim on the offer made before.
  a.send_keyed(link::Stop{});
  bench.run_ms(2);
  EXPECT_EQ(last_of(a.refusals).reason, Refusal::kNoSession);
  bench.run_ms(100);
  bench.inject(testing::keyed_frame(link::SessionClaim{kStationB, b.offers[0].nonce}, link::address::kStation,
                                    1, b.offers[0].nonce, a.keys()));
  bench.run_ms(2);
  ASSERT_FALSE(b.refusals.empty());
  EXPECT_EQ(last_of(b.refusals).reason, Refusal::kStaleNonce);
  ASSERT_TRUE(a.connect());  // a new Hello, a new session
  EXPECT_TRUE(bench.robot().in_session());
}

TEST(KeyedRobot, ProvisionKeyOnTheBenchPortStoresTheKeyAndAnswersFromTheRadioItIsRefused) {
  Bench bench(std::nullopt);
  KeyedStation a(bench, kStationA, test_key(3));
  ASSERT_TRUE(a.connect());  // unkeyed: the Hello answered at once
  ASSERT_FALSE(bench.robot().keyed());
  const auto before = bench.counters();
  // From the radio, even from the owner: ignored and counted, nothing stored.
  // (A ProvisionKey frame, 41 bytes, does not fit a radio payload; one of its type that does.)
  std::array<std::uint8_t, 16> half_key{};
  std::array<std::uint8_t, hal::kRadioMaxPayload> raw{};
  const auto size = link::encode_raw_frame(
      link::Header{link::kProtocolVersion, link::MessageType::kProvisionKey, a.address(), kRobot, 1},
      half_key, raw);
  ASSERT_TRUE(size.has_value());
  bench.inject(Bytes(raw.begin(), raw.begin() + static_cast<long>(*size)));
  bench.run_ms(5);
  EXPECT_EQ(bench.counters().frames_refused, before.frames_refused + 1);
  EXPECT_EQ(bench.counters().frames_ignored, before.frames_ignored);
  EXPECT_EQ(bench.storage.stores, 0);
  EXPECT_FALSE(bench.robot().keyed());

  auto provision = [&](const link::LinkKey& key) -> std::optional<link::ProvisionResult> {
    std::array<std::uint8_t, link::kMaxWireFrameSize> wire{};
    const auto n = link::encode_message(link::ProvisionKey{key}, link::address::kStation, kRobot, 0, wire);
    bench.serial.to_robot.insert(bench.serial.to_robot.end(), wire.begin(),
                                 wire.begin() + static_cast<long>(*n));
    bench.serial.from_robot.clear();
    bench.run_ms(5);
    std::optional<link::ProvisionResult> result;
    link::Deframer d;
    d.feed(bench.serial.from_robot, [&](const link::FrameView& f) {
      EXPECT_EQ(f.header.destination, link::address::kStation);
      result = link::decode_message<link::ProvisionResult>(f);
    });
    return result;
  };
  const auto stored = provision(test_key(3));
  ASSERT_TRUE(stored.has_value());
  EXPECT_EQ(stored->outcome, link::ProvisionOutcome::kStored);
  EXPECT_EQ(stored->check_value, link::KeySchedule(test_key(3)).check_value());
  EXPECT_EQ(bench.storage.key(), test_key(3));
  EXPECT_TRUE(bench.robot().keyed());
  EXPECT_FALSE(bench.robot().owner_address().has_value());  // the unkeyed owner is gone
  ASSERT_TRUE(a.connect());                                 // now through a NonceOffer and a claim
  EXPECT_EQ(a.offers.size(), 1u);

  // Running: busy, nothing stored.
  ASSERT_TRUE(a.upload(straight(), 100, 1));
  a.send_keyed(start_for(straight()));
  a.run = a.counter();
  ASSERT_TRUE(bench.run_until([&] { return bench.robot().state() == link::RobotState::kRunning; }, 50));
  const auto busy = provision(test_key(4));
  ASSERT_TRUE(busy.has_value());
  EXPECT_EQ(busy->outcome, link::ProvisionOutcome::kBusy);
  EXPECT_EQ(busy->check_value, 0u);
  EXPECT_EQ(bench.storage.key(), test_key(3));
  EXPECT_EQ(bench.robot().state(), link::RobotState::kRunning);

  // Not running: a new key drops the session (a's frames no longer verify: no session).
  a.send_keyed(link::Stop{});
  bench.run_ms(1500);
  const auto replaced = provision(test_key(4));
  ASSERT_TRUE(replaced.has_value());
  EXPECT_EQ(replaced->outcome, link::ProvisionOutcome::kStored);
  EXPECT_EQ(replaced->check_value, link::KeySchedule(test_key(4)).check_value());
  EXPECT_FALSE(bench.robot().in_session());
  EXPECT_FALSE(bench.robot().owner_address().has_value());
  a.send_keyed(link::Stop{});
  bench.run_ms(150);
  EXPECT_EQ(last_of(a.refusals).reason, Refusal::kNoSession);

  // A storage that fails: kStorageFailed, check value 0.
  bench.storage.fail_store = true;
  const auto failed = provision(test_key(5));
  ASSERT_TRUE(failed.has_value());
  EXPECT_EQ(failed->outcome, link::ProvisionOutcome::kStorageFailed);
  EXPECT_EQ(failed->check_value, 0u);
  EXPECT_FALSE(bench.robot().keyed());  // what the storage holds now: nothing
}

// The robot wipes its bench deframer's finished frames after every read; a ProvisionKey split across two
// reads (two written back to back: the second crosses the kBenchBytesPerTick boundary) survives that.
TEST(KeyedRobot, AProvisionKeySplitAcrossTwoBenchReadsIsStored) {
  Bench bench(std::nullopt);
  std::array<std::uint8_t, 2 * link::kMaxWireFrameSize> wire{};
  const auto first =
      link::encode_message(link::ProvisionKey{test_key(3)}, link::address::kStation, kRobot, 0, wire);
  ASSERT_TRUE(first.has_value());
  const auto second = link::encode_message(link::ProvisionKey{test_key(4)}, link::address::kStation, kRobot,
                                           1, std::span<std::uint8_t>(wire).subspan(*first));
  ASSERT_TRUE(second.has_value());
  ASSERT_LT(*first, robot::kBenchBytesPerTick);
  ASSERT_GT(*first + *second, robot::kBenchBytesPerTick);  // the second frame is split across two reads
  bench.serial.to_robot.insert(bench.serial.to_robot.end(), wire.begin(),
                               wire.begin() + static_cast<long>(*first + *second));
  bench.run_ms(5);
  std::vector<link::ProvisionResult> results;
  link::Deframer d;
  d.feed(bench.serial.from_robot, [&](const link::FrameView& f) {
    const auto r = link::decode_message<link::ProvisionResult>(f);
    ASSERT_TRUE(r.has_value());
    results.push_back(*r);
  });
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].outcome, link::ProvisionOutcome::kStored);
  EXPECT_EQ(results[0].check_value, link::KeySchedule(test_key(3)).check_value());
  EXPECT_EQ(results[1].outcome, link::ProvisionOutcome::kStored);
  EXPECT_EQ(results[1].check_value, link::KeySchedule(test_key(4)).check_value());
  EXPECT_EQ(bench.storage.key(), test_key(4));
  EXPECT_EQ(bench.robot().key_check_value(), link::KeySchedule(test_key(4)).check_value());
  EXPECT_EQ(bench.counters().frames_malformed, 0u);
}

TEST(KeyedRobot, WithoutABenchPortNothingIsProvisioned) {
  Bench bench(std::nullopt, false);
  std::array<std::uint8_t, link::kMaxWireFrameSize> wire{};
  const auto n =
      link::encode_message(link::ProvisionKey{test_key(3)}, link::address::kStation, kRobot, 0, wire);
  bench.serial.to_robot.insert(bench.serial.to_robot.end(), wire.begin(),
                               wire.begin() + static_cast<long>(*n));
  bench.run_ms(5);
  EXPECT_EQ(bench.storage.stores, 0);
  EXPECT_TRUE(bench.serial.from_robot.empty());
  EXPECT_EQ(bench.serial.to_robot.size(), *n);  // never read
}

TEST(KeyedRobot, ThePaperSquareKeyedGivesTheSameControlSamplesAsUnkeyed) {
  const auto samples = paper_square();
  constexpr std::uint32_t kStartAtMs = 20000;  // the same plant time in both runs
  auto run = [&](bool keyed) {
    Bench bench(keyed ? std::optional<link::LinkKey>(test_key(1)) : std::nullopt);
    KeyedStation a(bench, kStationA, keyed ? std::optional<link::LinkKey>(test_key(1)) : std::nullopt);
    EXPECT_TRUE(a.connect());
    EXPECT_TRUE(keyed ? a.upload(samples, 100, 1) : a.upload_plain(samples, 100, 1));
    EXPECT_LT(bench.now_ms, kStartAtMs);
    bench.run_ms(kStartAtMs - bench.now_ms);
    if (keyed) {
      a.send_keyed(start_for(samples));
      a.run = a.counter();
    } else {
      a.send_plain(start_for(samples));
    }
    EXPECT_TRUE(bench.run_until([&] { return bench.robot().state() == link::RobotState::kFinished; }, 90000));
    bench.run_ms(500);
    std::vector<Bytes> out;
    for (const auto& t : a.telemetry) {
      Bytes b{static_cast<std::uint8_t>(t.header.type)};
      b.insert(b.end(), t.payload.begin(), t.payload.end());
      out.push_back(b);
    }
    return out;
  };
  const auto unkeyed = run(false);
  const auto keyed = run(true);
  ASSERT_GE(unkeyed.size(), 2u * (samples.size() - 1));  // pose and control per sample
  EXPECT_EQ(keyed, unkeyed);
}

}  // namespace
}  // namespace ts::firmware
