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

}  // namespace
}  // namespace ts::firmware
