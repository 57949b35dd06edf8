// The bridge application on the host backend: relaying, its own Hello, LinkStats.
#include <gtest/gtest.h>

#include "station.hpp"

namespace ts::firmware {
namespace {

using testing::Station;

TEST(BridgeApp, AnswersHelloAddressedToIt) {
  host::HostSystem system(host::HostSystemConfig{});
  Station station(system);
  station.run_ms(50);
  const std::size_t before = station.hellos.size();
  station.send(link::Hello{}, link::address::kBridge);
  station.run_ms(50);
  ASSERT_EQ(station.hellos.size(), before + 1);
  EXPECT_EQ(station.hellos.back().source, link::address::kBridge);
  EXPECT_EQ(station.hellos.back().msg.robot_id, 0);
}

TEST(BridgeApp, CountsFramesBothWaysInLinkStatsOncePerSecond) {
  host::HostSystem system(host::HostSystemConfig{});
  Station station(system, link::address::robot(0), 0x5EED0001u, false);  // the bridge counts, unowned
  station.heartbeat_period_ms = 100;
  station.run_ms(3050);
  ASSERT_EQ(station.link_stats.size(), 3u);
  for (const auto& s : station.link_stats) EXPECT_EQ(s.source, link::address::kBridge);
  const link::LinkStats& last = station.link_stats.back().msg;
  // Station heartbeats at 10 Hz from t = 0 until the stats at t = 3000 ms, minus those still on the line.
  EXPECT_GE(last.frames_station_to_robot, 29u);
  EXPECT_LE(last.frames_station_to_robot, 31u);
  // The robot's hello and its 5 Hz heartbeats, minus those still in the air (10 ms latency).
  EXPECT_GE(last.frames_robot_to_station, 1u + 14u);
  EXPECT_LE(last.frames_robot_to_station, 1u + 15u);
  EXPECT_EQ(last.radio_retries, 0u);
  EXPECT_EQ(last.radio_losses, 0u);
}

TEST(BridgeApp, ReportsRadioRetriesAndLosses) {
  host::HostSystemConfig c;
  c.radio.drop_every_nth = 2;  // every second attempt lost
  c.radio.auto_retransmits = 1;
  host::HostSystem system(c);
  Station station(system);
  station.run_ms(2050);
  ASSERT_FALSE(station.link_stats.empty());
  const link::LinkStats& s = station.link_stats.back().msg;
  EXPECT_GT(s.radio_retries, 0u);
  EXPECT_EQ(s.radio_losses, 0u);  // the retry always gets through
  host::HostSystemConfig lossy;
  lossy.radio.drop_every_nth = 1;  // nothing gets through
  lossy.radio.auto_retransmits = 2;
  host::HostSystem dead(lossy);
  Station alone(dead);
  alone.run_ms(1050);
  ASSERT_FALSE(alone.link_stats.empty());
  EXPECT_EQ(alone.link_stats.back().msg.radio_retries, 2 * alone.link_stats.back().msg.radio_losses);
  EXPECT_GE(alone.link_stats.back().msg.radio_losses, 9u);
  EXPECT_EQ(alone.link_stats.back().msg.frames_robot_to_station, 0u);
}

// Two stations' bridges on one radio channel (trackstation-robot-sim --second-link): the second
// station's Hello reaches the robot through its own bridge and is refused; the robot's frames reach
// both bridges, and each relays them to its station.
TEST(BridgeApp, TwoBridgesShareTheRobotsRadioChannel) {
  host::HostSystemConfig c;
  c.bridges = 2;
  host::HostSystem system(c);
  ASSERT_EQ(system.bridge_count(), 2u);
  Station a(system);  // bridge 0: takes the robot
  ASSERT_NE(a.source(), link::address::kStation);
  Station b(system, link::address::robot(0), 0x5EED0002u, false, 1);
  EXPECT_FALSE(b.greet());
  EXPECT_TRUE(b.refused());
  EXPECT_GE(system.robot().counters().hellos_refused, 1u);

  a.on_step = [&] { b.receive(); };
  b.hellos.clear();
  b.statuses.clear();
  a.statuses.clear();
  a.run_ms(1500);
  // The robot's heartbeats (to A's session address) reach both stations; each bridge says its own
  // LinkStats to its own station.
  EXPECT_GE(a.robot_heartbeats.size(), 5u);
  ASSERT_GE(b.robot_heartbeats.size(), 5u);
  for (const auto& h : b.robot_heartbeats) EXPECT_EQ(h.source, link::address::robot(0));
  ASSERT_FALSE(b.link_stats.empty());
  EXPECT_GE(b.link_stats.back().msg.frames_robot_to_station, 5u);
  // What each station sent went through its own bridge only: B said Hello (and heartbeated) while it
  // greeted, A heartbeats all along.
  ASSERT_FALSE(a.link_stats.empty());
  EXPECT_GE(b.link_stats.back().msg.frames_station_to_robot, 1u);
  EXPECT_LT(b.link_stats.back().msg.frames_station_to_robot, 5u);
  EXPECT_GE(a.link_stats.back().msg.frames_station_to_robot, 10u);
  EXPECT_EQ(system.robot().owner_address(), a.source());
  EXPECT_THROW(system.serial_write(2, std::span<const std::uint8_t>()), std::out_of_range);
}

}  // namespace
}  // namespace ts::firmware
