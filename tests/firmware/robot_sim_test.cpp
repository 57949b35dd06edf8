// trackstation-robot-sim as a process: its pty, --link, --second-link, reopen, unplug/replug, bad options.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <sys/stat.h>

#include "child_process.hpp"
#include "trackstation/core/angles.hpp"
#include "trackstation/core/controller.hpp"
#include "trackstation/core/plant.hpp"
#include "trackstation/core/runner.hpp"
#include "trackstation/core/trajectory.hpp"
#include "trackstation/link/auth.hpp"
#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/link/upload.hpp"
#include "wire_samples.hpp"

namespace {

namespace fs = std::filesystem;
using ts::test_child::Clock;

using ts::test_child::Child;
using ts::test_child::open_port;
using ts::test_child::read_line;
using ts::test_child::wait_exit;

Child spawn(const std::vector<std::string>& args) {
  return ts::test_child::spawn(TS_ROBOT_SIM, args);
}

std::string temp_link(const char* name) {
  return (fs::temp_directory_path() /
          (std::string("ts-robot-sim-") + std::to_string(::getpid()) + "-" + name))
      .string();
}

using ts::test_child::read_all;

/// Writes `wire` to fd and collects the frames that come back for up to `timeout_ms` or until `done` says
/// so; `on_frame` sees each (the view is valid only during the call).
template <typename OnFrame>
void exchange(int fd, std::span<const std::uint8_t> wire, int timeout_ms, OnFrame on_frame) {
  ASSERT_EQ(::write(fd, wire.data(), wire.size()), static_cast<ssize_t>(wire.size()));
  ts::link::Deframer deframer;
  bool done = false;
  const auto end = Clock::now() + std::chrono::milliseconds(timeout_ms);
  std::array<std::uint8_t, 256> buffer{};
  while (!done && Clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t r = ::read(fd, buffer.data(), buffer.size());
    if (r <= 0) continue;
    deframer.feed(std::span<const std::uint8_t>(buffer).first(static_cast<std::size_t>(r)),
                  [&](const ts::link::FrameView& f) { done = done || on_frame(f); });
  }
}

/// Sends a Hello (with `station_id`: asking for the robot) to `to` and waits for a Hello from it (for
/// that station id, when one is given).
std::optional<ts::link::Hello> hello_exchange(int fd, std::uint8_t to, std::uint8_t sequence,
                                              std::uint32_t station_id = 0) {
  std::array<std::uint8_t, ts::link::kMaxWireFrameSize> wire{};
  ts::link::Hello hello;
  hello.station_id = station_id;
  const auto n = ts::link::encode_message(hello, ts::link::address::kStation, to, sequence, wire);
  std::optional<ts::link::Hello> got;
  if (!n) return got;
  exchange(fd, std::span<const std::uint8_t>(wire).first(*n), 5000, [&](const ts::link::FrameView& f) {
    const auto h = ts::link::decode_message<ts::link::Hello>(f);
    if (f.header.source == to && h && (station_id == 0 || h->station_id == station_id)) got = h;
    return got.has_value();
  });
  return got;
}

ts::link::LinkKey test_key(std::uint8_t seed) {
  ts::link::LinkKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(seed ^ (13 * i));
  return k;
}

std::string key_file_text(const ts::link::LinkKey& key) {
  std::array<char, ts::link::kKeyFileSize> text{};
  EXPECT_TRUE(ts::link::format_key_file(key, text));
  return std::string(text.data(), text.size());
}

void write_file(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
}

std::string read_file(const std::string& path) {
  std::string text;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return text;
  char buffer[256];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) text.append(buffer, n);
  std::fclose(f);
  return text;
}

/// What the robot answers to an unkeyed Hello taking it on `fd`: its Hello (no key) or a NonceOffer (a key).
struct HelloAnswer {
  std::optional<ts::link::Hello> hello;
  std::optional<ts::link::NonceOffer> offer;
};
HelloAnswer hello_answer(int fd, std::uint8_t sequence, std::uint32_t station_id) {
  HelloAnswer a;
  std::array<std::uint8_t, ts::link::kMaxWireFrameSize> wire{};
  ts::link::Hello hello;
  hello.station_id = station_id;
  const auto n = ts::link::encode_message(hello, ts::link::address::kStation, ts::link::address::robot(0),
                                          sequence, wire);
  EXPECT_TRUE(n.has_value());
  if (!n) return a;
  exchange(fd, std::span<const std::uint8_t>(wire).first(*n), 5000, [&](const ts::link::FrameView& f) {
    if (f.header.source != ts::link::address::robot(0)) return false;
    // Only the answer to this Hello (the robot's start-up Hello names no station).
    if (auto h = ts::link::decode_message<ts::link::Hello>(f); h && !f.keyed && h->station_id == station_id)
      a.hello = h;
    if (auto o = ts::link::decode_message<ts::link::NonceOffer>(f); o && o->station_id == station_id)
      a.offer = o;
    return a.hello.has_value() || a.offer.has_value();
  });
  return a;
}

/// A ProvisionKey for `key` written to `fd`; the ProvisionResult that comes back (nullopt: none in
/// `timeout_ms`).
std::optional<ts::link::ProvisionResult> provision(int fd, const ts::link::LinkKey& key,
                                                   int timeout_ms = 5000) {
  std::array<std::uint8_t, ts::link::kMaxWireFrameSize> wire{};
  const auto n = ts::link::encode_message(ts::link::ProvisionKey{key}, ts::link::address::kStation,
                                          ts::link::address::robot(0), 0, wire);
  EXPECT_TRUE(n.has_value());
  std::optional<ts::link::ProvisionResult> result;
  if (!n) return result;
  exchange(fd, std::span<const std::uint8_t>(wire).first(*n), timeout_ms, [&](const ts::link::FrameView& f) {
    if (f.header.destination == ts::link::address::kStation)
      result = ts::link::decode_message<ts::link::ProvisionResult>(f);
    return result.has_value();
  });
  return result;
}

TEST(RobotSim, BadOptionIsOneLineOnStderrAndExit2) {
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"--loss", "1.5"},
                                             {"--speed", "0"},
                                             {"--initial", "1,2"},
                                             {"--bogus"},
                                             {"--profile", "/nonexistent.json"},
                                             {"--link", "/nonexistent-dir/port"},
                                             {"--second-link", "/nonexistent-dir/port"},
                                             {"--second-link", ""},
                                             {"--link", "/tmp/same-port", "--second-link", "/tmp/same-port"},
                                             {"--unplug-at", "5", "--unplug-in-run", "5"},
                                             {"--replug-after", "1"},
                                             {"--key-file", ""},
                                             {"--key-file", "/"},
                                             {"--provision-link", "/tmp/bench-port"},
                                             {"--key-file", "/tmp/no-such.key", "--link", "/tmp/same-port",
                                              "--provision-link", "/tmp/same-port"}}) {
    Child c = spawn(args);
    EXPECT_EQ(wait_exit(c.pid, 5000), 2) << args[0];
    std::array<char, 1024> text{};
    const ssize_t n = ::read(c.err, text.data(), text.size());
    ASSERT_GT(n, 0);
    const std::string s(text.data(), static_cast<std::size_t>(n));
    EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1) << s;
    EXPECT_EQ(s.rfind("trackstation-robot-sim: ", 0), 0u) << s;
    ::close(c.out);
    ::close(c.err);
  }
}

// --second-link at a path that is not a symlink is not replaced, the first link is not left behind
// and no pty is announced; the message names the option and the path.
TEST(RobotSim, SecondLinkOverAFileIsRefusedAndLeavesNoFirstLink) {
  const std::string first = temp_link("e1"), second = temp_link("e2");
  {
    std::FILE* f = std::fopen(second.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fclose(f);
  }
  Child c = spawn({"--link", first, "--second-link", second});
  EXPECT_EQ(wait_exit(c.pid, 5000), 2);
  std::array<char, 1024> text{};
  const ssize_t n = ::read(c.err, text.data(), text.size());
  ASSERT_GT(n, 0);
  const std::string s(text.data(), static_cast<std::size_t>(n));
  EXPECT_EQ(s, "trackstation-robot-sim: --second-link: " + second +
                   " exists and is not a symlink (not replaced)\n");
  EXPECT_TRUE(fs::is_regular_file(second));
  EXPECT_FALSE(fs::exists(fs::symlink_status(first)));
  EXPECT_EQ(::read(c.out, text.data(), text.size()), 0) << "a pty was announced";
  fs::remove(second);
  ::close(c.out);
  ::close(c.err);
}

// Two bridges on one radio channel: each pty has its bridge (it answers Hello), both reach the
// robot, and the robot's answers reach both: a Hello taking the robot on the first link is answered
// there with a session address; another station's Hello on the second is refused there. Both symlinks
// go on exit.
TEST(RobotSim, SecondLinkIsASecondBridgeOnTheSameRadioChannel) {
  const std::string first = temp_link("f1"), second = temp_link("f2");
  Child c = spawn({"--link", first, "--second-link", second, "--quit-after", "60"});
  const auto line1 = read_line(c.out, 5000), line2 = read_line(c.out, 5000);
  ASSERT_TRUE(line1.has_value() && line2.has_value());
  ASSERT_EQ(line1->rfind("pty: /dev/pts/", 0), 0u) << *line1;
  ASSERT_EQ(line2->rfind("second pty: /dev/pts/", 0), 0u) << *line2;
  EXPECT_EQ(fs::read_symlink(first).string(), line1->substr(5));
  EXPECT_EQ(fs::read_symlink(second).string(), line2->substr(12));
  EXPECT_NE(line1->substr(5), line2->substr(12));
  const int a = open_port(first), b = open_port(second);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  EXPECT_TRUE(hello_exchange(b, ts::link::address::kBridge, 0).has_value());
  const auto taken = hello_exchange(a, ts::link::address::robot(0), 0, 0x5EED00A1u);
  ASSERT_TRUE(taken.has_value());
  EXPECT_NE(taken->session_address, 0);
  const auto refused = hello_exchange(b, ts::link::address::robot(0), 1, 0x5EED00B2u);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->session_address, 0);
  ::close(a);
  ::close(b);
  ::kill(c.pid, SIGTERM);
  EXPECT_EQ(wait_exit(c.pid, 5000), 0);
  EXPECT_FALSE(fs::exists(fs::symlink_status(first)));
  EXPECT_FALSE(fs::exists(fs::symlink_status(second)));
  ::close(c.out);
  ::close(c.err);
}

TEST(RobotSim, PtyAnswersSurvivesReopenAndQuitsRemovingTheLink) {
  const std::string link = temp_link("a");
  Child c = spawn({"--link", link, "--speed", "5", "--quit-after", "30"});
  const auto line = read_line(c.out, 5000);
  ASSERT_TRUE(line.has_value());
  ASSERT_EQ(line->rfind("pty: /dev/pts/", 0), 0u) << *line;
  EXPECT_EQ(fs::read_symlink(link).string(), line->substr(5));

  int fd = open_port(link);
  ASSERT_GE(fd, 0);
  EXPECT_TRUE(hello_exchange(fd, ts::link::address::kBridge, 0).has_value());
  EXPECT_TRUE(hello_exchange(fd, ts::link::address::robot(0), 1).has_value());
  ::close(fd);  // the station goes away ...
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  fd = open_port(link);  // ... and comes back
  ASSERT_GE(fd, 0);
  EXPECT_TRUE(hello_exchange(fd, ts::link::address::robot(0), 2).has_value());
  ::close(fd);
  ::kill(c.pid, SIGTERM);
  EXPECT_EQ(wait_exit(c.pid, 5000), 0);
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));
  ::close(c.out);
  ::close(c.err);
}

TEST(RobotSim, UnplugAndReplugAtTheSameLink) {
  const std::string link = temp_link("b");
  // 10x: unplug at 5 s simulated (0.5 s wall), back 5 s simulated later.
  Child c = spawn(
      {"--link", link, "--speed", "10", "--unplug-at", "5", "--replug-after", "5", "--quit-after", "30"});
  const auto first = read_line(c.out, 5000);
  ASSERT_TRUE(first.has_value());
  int fd = open_port(link);
  ASSERT_GE(fd, 0);
  EXPECT_TRUE(hello_exchange(fd, ts::link::address::robot(0), 0).has_value());
  // The port goes away: the open slave hangs up and the symlink disappears.
  bool hung_up = false;
  const auto end = Clock::now() + std::chrono::seconds(5);
  while (!hung_up && Clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    ::poll(&p, 1, 50);
    std::array<std::uint8_t, 256> buffer{};
    if ((p.revents & (POLLHUP | POLLERR)) ||
        (p.revents & POLLIN && ::read(fd, buffer.data(), buffer.size()) == 0))
      hung_up = true;
  }
  EXPECT_TRUE(hung_up);
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));  // removed before the master closed
  ::close(fd);
  const auto second = read_line(c.out, 5000);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->rfind("pty: /dev/pts/", 0), 0u);
  EXPECT_EQ(fs::read_symlink(link).string(), second->substr(5));
  fd = open_port(link);
  ASSERT_GE(fd, 0);
  EXPECT_TRUE(hello_exchange(fd, ts::link::address::robot(0), 1).has_value());
  ::close(fd);
  EXPECT_EQ(wait_exit(c.pid, 10000), 0);  // --quit-after 30 s simulated = 3 s wall
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));
  ::close(c.out);
  ::close(c.err);
}

/// A station on the wall clock on the robot-sim's pty `fd`: take() the robot, then each turn() sends the
/// upload of `samples` (Ts = 0.1 s) and, once the robot verified it, `start`; the test sends its own
/// heartbeats with send() and sees every frame that comes back.
class WallClockStation {
 public:
  WallClockStation(int fd, std::span<const ts::link::TrajectorySampleWire> samples,
                   const ts::link::StartRun& start)
      : fd_(fd), sender_(samples, 100, 1), start_(start) {}

  /// [ms] of wall clock since this station was made.
  std::uint32_t now_ms() const {
    return static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0_).count());
  }

  /// Takes the robot as `station_id`: its answer assigns the session address every frame comes from.
  ::testing::AssertionResult take(std::uint32_t station_id) {
    const auto taken = hello_exchange(fd_, ts::link::address::robot(0), 0, station_id);
    if (!taken) return ::testing::AssertionFailure() << "no Hello from the robot";
    if (taken->session_address == 0)
      return ::testing::AssertionFailure() << "the robot assigned no session address";
    source_ = taken->session_address;
    return ::testing::AssertionSuccess();
  }

  /// What the upload has due, as the frame it names (an UploadBegin or an UploadChunk).
  void send(const ts::link::UploadOutgoing& out) {
    if (out.type == ts::link::MessageType::kUploadBegin) {
      send(out.begin);
    } else {
      send(out.chunk);
    }
  }
  /// `msg` to the robot from the session address.
  template <typename Msg>
  void send(const Msg& msg) {
    std::array<std::uint8_t, ts::link::kMaxWireFrameSize> wire{};
    const auto n = ts::link::encode_message(msg, source_, ts::link::address::robot(0), sequence_++, wire);
    ASSERT_TRUE(n.has_value());
    const ssize_t w = ::write(fd_, wire.data(), *n);
    ASSERT_EQ(w, static_cast<ssize_t>(*n)) << std::strerror(errno) << " at " << now_ms() << " ms";
  }

  /// One turn at `now` (of now_ms()): until the run is started, what the upload has due and, once it
  /// is verified, the StartRun; then up to 2 ms for bytes, each frame that came to the upload and
  /// then to on_frame(frame, its now_ms()). Fails when the upload has failed.
  template <typename OnFrame>
  ::testing::AssertionResult turn(std::uint32_t now, OnFrame on_frame) {
    namespace link = ts::link;
    if (!started_) {
      sender_.tick(now);
      while (auto out = sender_.poll(now)) send(*out);
      if (sender_.state() == link::UploadSenderState::kFailed)
        return ::testing::AssertionFailure() << "the upload failed at " << now << " ms";
      if (sender_.state() == link::UploadSenderState::kDone) {
        send(start_);
        started_ = true;
      }
    }
    pollfd p{fd_, POLLIN, 0};
    ::poll(&p, 1, 2);
    const ssize_t n = ::read(fd_, buffer_.data(), buffer_.size());
    if (n <= 0) return ::testing::AssertionSuccess();
    deframer_.feed(std::span<const std::uint8_t>(buffer_).first(static_cast<std::size_t>(n)),
                   [&](const link::FrameView& f) {
                     const std::uint32_t t = now_ms();
                     if (auto m = link::decode_message<link::UploadAck>(f)) sender_.on_ack(*m, t);
                     if (auto m = link::decode_message<link::UploadResult>(f)) sender_.on_result(*m, t);
                     on_frame(f, t);
                   });
    return ::testing::AssertionSuccess();
  }

 private:
  int fd_;
  Clock::time_point t0_ = Clock::now();
  ts::link::UploadSender sender_;
  ts::link::StartRun start_;
  ts::link::Deframer deframer_;
  std::array<std::uint8_t, 512> buffer_{};
  std::uint8_t source_ = 0;
  std::uint8_t sequence_ = 1;  // 0 was the Hello's
  bool started_ = false;
};

TEST(RobotSim, PaperSquareOverThePtyAt20xMatchesCoreClosedLoop) {
  namespace link = ts::link;
  namespace core = ts::core;
  const std::string path = temp_link("c");
  Child c = spawn({"--link", path, "--speed", "20", "--initial", "0,-0.5,0", "--quit-after", "300"});
  ASSERT_TRUE(read_line(c.out, 5000).has_value());
  const int fd = open_port(path);
  ASSERT_GE(fd, 0);

  core::SegmentPath square{{0, 0, 0},
                           {core::Straight{0.1, 20}, core::HeadingChange{M_PI / 2}, core::Straight{0.1, 20},
                            core::HeadingChange{M_PI / 2}, core::Straight{0.1, 20},
                            core::HeadingChange{M_PI / 2}, core::Straight{0.1, 20}}};
  const core::Trajectory trajectory = core::sample_segments(square, 0.1);
  const std::vector<link::TrajectorySampleWire> samples = ts::firmware::testing::wire_samples(trajectory);

  // A station on the real clock. Heartbeats every 10 ms of wall time = 200 ms of simulated time at 20x;
  // the failsafe timeout is the default 0.5 s of wall time (10 s simulated).
  WallClockStation station(fd, samples,
                           link::StartRun{link::trajectory_hash(100, samples), 0.0f, -0.5f, 0.0f});
  ASSERT_TRUE(station.take(0x5EED0001u));
  std::vector<link::RobotState> states;
  std::map<std::uint32_t, link::TelemetryPose> poses;
  std::map<std::uint32_t, link::TelemetryControl> controls;
  std::uint32_t last_heartbeat = 0;
  while (station.now_ms() < 30000 && !(states.size() > 0 && states.back() == link::RobotState::kFinished)) {
    const std::uint32_t now = station.now_ms();
    if (now - last_heartbeat >= 10) {
      last_heartbeat = now;
      station.send(link::Heartbeat{now, 0});
    }
    ASSERT_TRUE(station.turn(now, [&](const link::FrameView& f, std::uint32_t) {
      if (auto m = link::decode_message<link::Status>(f)) states.push_back(m->state);
      if (auto m = link::decode_message<link::TelemetryPose>(f)) poses[m->t_ms] = *m;
      if (auto m = link::decode_message<link::TelemetryControl>(f)) controls[m->t_ms] = *m;
    }));
  }
  ::close(fd);
  ::kill(c.pid, SIGTERM);
  EXPECT_EQ(wait_exit(c.pid, 5000), 0);
  ::close(c.out);
  ::close(c.err);
  EXPECT_EQ(states, (std::vector<link::RobotState>{link::RobotState::kLoaded, link::RobotState::kRunning,
                                                   link::RobotState::kFinished}));

  core::RobotPlant plant(core::RobotProfile{}, 1);
  core::LinearTrackingController controller(core::FixedGains{});
  const core::RunResult run =
      core::run_closed_loop(trajectory, controller, plant, core::Pose{0, -0.5, 0}, core::DriveGeometry{});
  ASSERT_EQ(poses.size(), run.samples.size());
  ASSERT_EQ(controls.size(), run.samples.size());
  double dpos = 0, de = 0;
  for (std::size_t k = 0; k < run.samples.size(); ++k) {
    const auto pose = poses.find(static_cast<std::uint32_t>(k * 100));
    const auto control = controls.find(static_cast<std::uint32_t>(k * 100));
    ASSERT_TRUE(pose != poses.end() && control != controls.end()) << k;
    const link::TelemetrySample t = link::telemetry_sample(pose->second, control->second);
    const core::RunSample& s = run.samples[k];
    dpos = std::max({dpos, std::abs(t.x_m - s.pose.x_m), std::abs(t.y_m - s.pose.y_m)});
    de = std::max({de, std::abs(t.e2_m - s.control.error.e2_m),
                   std::abs(ts::core::wrap_to_pi(t.theta_rad - s.pose.theta_rad))});
  }
  std::printf("over the pty at 20x: %zu samples, pose %.3g m, e2/heading %.3g\n", run.samples.size(), dpos,
              de);
  const double count = 2.0 * M_PI * 0.08 / core::RobotProfile{}.counts_per_wheel_rev();
  EXPECT_LE(dpos, 0.0005 + 2 * count);
  EXPECT_LE(de, 0.0005 + 2 * count / 0.4);
}

// The robot's failsafe is 0.5 s of wall time at any --speed (issue 13: at 20 x it was 0.5 s of
// simulated time, 25 ms of wall time, and a station heartbeating at its default 5 Hz was aborted
// 0.2 s into the run). Heartbeats every 200 ms of wall time (4 s simulated) keep the robot running
// for a second of wall time; after the last one the robot aborts 0.5 s of wall time later.
TEST(RobotSim, FailsafeIsHalfASecondOfWallTimeAtSpeed20) {
  namespace link = ts::link;
  const std::string path = temp_link("d");
  Child c = spawn({"--link", path, "--speed", "20", "--quit-after", "600"});
  ASSERT_TRUE(read_line(c.out, 5000).has_value());
  const int fd = open_port(path);
  ASSERT_GE(fd, 0);

  // A straight line of 60 s (3 s of wall time at 20 x), 601 samples at Ts = 0.1 s.
  std::vector<link::TrajectorySampleWire> samples;
  for (int k = 0; k <= 600; ++k) samples.push_back({0.01f * static_cast<float>(k), 0.0f, 0.0f, 0.1f, 0.0f});
  WallClockStation station(fd, samples,
                           link::StartRun{link::trajectory_hash(100, samples), 0.0f, 0.0f, 0.0f});
  ASSERT_TRUE(station.take(0x5EED0002u));
  std::optional<std::uint32_t> running_ms, aborted_ms, last_heartbeat_ms;
  std::uint16_t aborted_faults = 0;
  std::uint32_t last_heartbeat = 0;
  while (station.now_ms() < 20000 && !aborted_ms) {
    const std::uint32_t now = station.now_ms();
    // 5 Hz until 1 s of wall time after the start, then silence.
    const bool heartbeating = !running_ms || now < *running_ms + 1000;
    if (heartbeating && now - last_heartbeat >= 200) {
      last_heartbeat = now;
      station.send(link::Heartbeat{now, 0});
      if (running_ms) last_heartbeat_ms = now;
    }
    ASSERT_TRUE(station.turn(now, [&](const link::FrameView& f, std::uint32_t t) {
      if (auto m = link::decode_message<link::Status>(f)) {
        if (m->state == link::RobotState::kRunning && !running_ms) running_ms = t;
        if (m->state == link::RobotState::kAborted && !aborted_ms) {
          aborted_ms = t;
          aborted_faults = m->faults;
        }
      }
    }));
  }
  ::close(fd);
  ::kill(c.pid, SIGTERM);
  EXPECT_EQ(wait_exit(c.pid, 5000), 0);
  ::close(c.out);
  ::close(c.err);
  ASSERT_TRUE(running_ms.has_value());
  ASSERT_TRUE(aborted_ms.has_value());
  ASSERT_TRUE(last_heartbeat_ms.has_value());
  EXPECT_EQ(aborted_faults, link::fault::kHeartbeatTimeout);
  std::printf("at 20x: running %u ms, last heartbeat %u ms, aborted %u ms of wall time\n", *running_ms,
              *last_heartbeat_ms, *aborted_ms);
  // Not before the heartbeats stopped, and about 0.5 s of wall time after the last one (the
  // simulator's clock may slip behind the wall clock on a busy machine, never run ahead of it).
  EXPECT_GT(*aborted_ms, *last_heartbeat_ms) << "aborted while the heartbeats came";
  EXPECT_GE(*aborted_ms - *last_heartbeat_ms, 450u);
  EXPECT_LE(*aborted_ms - *last_heartbeat_ms, 2000u);
}

// A malformed key file is refused before any pty is announced, in one line naming the file, the line and
// the column of the first wrong byte.
TEST(RobotSim, AMalformedKeyFileIsRefusedNamingTheFileLineAndColumn) {
  const std::string path = temp_link("bad.key");
  std::string text = key_file_text(test_key(1));
  text[20 + 3] = 'F';  // the fourth hex digit, upper case
  write_file(path, text);
  Child c = spawn({"--key-file", path, "--link", temp_link("bad-key-link")});
  EXPECT_EQ(wait_exit(c.pid, 5000), 2);
  const std::string err = read_all(c.err, 2000);
  EXPECT_EQ(err, "trackstation-robot-sim: --key-file: " + path +
                     ": line 1, column 24: not a key file: not a lowercase hex digit (0-9, a-f)\n");
  EXPECT_EQ(read_all(c.out, 1000), "") << "a pty was announced";
  EXPECT_FALSE(fs::exists(fs::symlink_status(temp_link("bad-key-link"))));
  fs::remove(path);
  ::close(c.out);
  ::close(c.err);
}

// With a key file the robot is keyed: an unkeyed Hello taking it is answered with a NonceOffer, not a
// Hello; and a ProvisionKey over the radio (the bridge's pty) is not answered.
TEST(RobotSim, AKeyFileMakesTheRobotKeyedAndTheRadioCannotProvisionIt) {
  const std::string path = temp_link("good.key"), link = temp_link("keyed");
  write_file(path, key_file_text(test_key(2)));
  Child c = spawn({"--link", link, "--key-file", path, "--quit-after", "60"});
  ASSERT_TRUE(read_line(c.out, 5000).has_value());
  const int fd = open_port(link);
  ASSERT_GE(fd, 0);
  const HelloAnswer a = hello_answer(fd, 0, 0x5EED00C3u);
  EXPECT_FALSE(a.hello.has_value());
  ASSERT_TRUE(a.offer.has_value());
  EXPECT_EQ(a.offer->station_id, 0x5EED00C3u);
  EXPECT_NE(a.offer->nonce, 0u);
  EXPECT_FALSE(provision(fd, test_key(3), 1500).has_value());
  EXPECT_EQ(read_file(path), key_file_text(test_key(2)));  // unchanged
  ::close(fd);
  ::kill(c.pid, SIGTERM);
  EXPECT_EQ(wait_exit(c.pid, 5000), 0);
  fs::remove(path);
  ::close(c.out);
  ::close(c.err);
}

// --provision-link is the robot's bench USB port: a ProvisionKey written there is answered there with
// ProvisionResult{stored, the key's check value}; the key file is written (mode 0600) and the robot is
// keyed from then on. stderr names the file and the check value, never the key.
TEST(RobotSim, ProvisionLinkStoresTheKeyFileAndAnswersWithTheKeyCheckValue) {
  const std::string dir = temp_link("provision-dir");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = dir + "/robot-0.key", link = temp_link("p-link"), bench = temp_link("p-bench");
  Child c = spawn({"--link", link, "--key-file", path, "--provision-link", bench, "--quit-after", "60"});
  const auto line1 = read_line(c.out, 5000), line2 = read_line(c.out, 5000);
  ASSERT_TRUE(line1.has_value() && line2.has_value());
  ASSERT_EQ(line2->rfind("provision pty: /dev/pts/", 0), 0u) << *line2;
  EXPECT_EQ(fs::read_symlink(bench).string(), line2->substr(15));

  const int radio = open_port(link), port = open_port(bench);
  ASSERT_GE(radio, 0);
  ASSERT_GE(port, 0);
  const HelloAnswer before = hello_answer(radio, 0, 0x5EED00D4u);
  EXPECT_TRUE(before.hello.has_value()) << "no key yet: an unkeyed robot";
  EXPECT_FALSE(before.offer.has_value());

  const ts::link::LinkKey key = test_key(4);
  const auto result = provision(port, key);
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->outcome, ts::link::ProvisionOutcome::kStored);
  EXPECT_EQ(result->check_value, ts::link::KeySchedule(key).check_value());
  EXPECT_EQ(read_file(path), key_file_text(key));
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1)
      << "a temporary file left";

  // The robot's session was dropped and it holds the key now.
  const HelloAnswer after = hello_answer(radio, 1, 0x5EED00D4u);
  EXPECT_TRUE(after.offer.has_value());
  EXPECT_FALSE(after.hello.has_value());

  ::close(radio);
  ::close(port);
  ::kill(c.pid, SIGTERM);
  EXPECT_EQ(wait_exit(c.pid, 5000), 0);
  EXPECT_FALSE(fs::exists(fs::symlink_status(bench)));
  char check[16];
  std::snprintf(check, sizeof check, "%08x", static_cast<unsigned>(result->check_value));
  const std::string err = read_all(c.err, 2000);
  EXPECT_NE(err.find("provisioned: key stored in " + path + " (key check " + check + ")"), std::string::npos)
      << err;
  EXPECT_EQ(err.find(key_file_text(key).substr(20, 64)), std::string::npos) << "the key on stderr";
  fs::remove_all(dir);
  ::close(c.out);
}

}  // namespace
