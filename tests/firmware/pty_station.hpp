#pragma once
// The station core on trackstation-robot-sim's ptys, for the system tests with two stations on one
// robot's radio channel (two_stations_test.cpp, two_stations_keyed_test.cpp).
//
// PtyStation is the station core (link/station/core's StationLink) on a real pty, on the wall clock;
// what a station core would not send (frames from another station's address, under a wrong key or
// none) is written as raw frames. Its bridge's traffic is sniffed: every robot Status, NonceOffer and
// AuthRefused heard, whoever it was addressed to (the robot's frames reach every bridge on its
// channel). Sim is trackstation-robot-sim with both links. ARunningBRefused is where most of the
// tests start (A running the paper square, B refused); the expect_* helpers are the checks both
// files make of the same robot behaviour (the run's end, the failsafe, the EmergencyStop). Every wait
// has a generous timeout.
//
// Thread: the test's. Times: wall clock [ms] since the first now_ms().

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "child_process.hpp"
#include "trackstation/core/trajectory.hpp"
#include "trackstation/link/auth.hpp"
#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/link/station/core/station_link.hpp"
#include "trackstation/link/upload.hpp"
#include "wire_samples.hpp"

namespace ts::test_station {

namespace fs = std::filesystem;
namespace link = ts::link;
namespace lst = ts::link::station;
using ts::test_child::Child;
using ts::test_child::Clock;

/// The two stations' ids: A takes the robot first, B comes second.
constexpr std::uint32_t kIdA = 0xA11CE001u, kIdB = 0xB0B00002u;

/// [ms] of wall clock since the first call: every station's clock.
inline std::uint64_t now_ms() {
  static const Clock::time_point t0 = Clock::now();
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0).count());
}

/// A robot frame heard on a station's bridge, whoever it was for.
template <typename Msg>
struct Heard {
  std::uint64_t at_ms;
  std::uint8_t destination;
  Msg message;
};
/// A robot Status heard on a station's bridge, whoever it was for.
struct HeardStatus {
  std::uint64_t at_ms;
  std::uint8_t destination;
  link::Status status;
};

/// Reads a pty's bytes and keeps what the robot said on it (Status, NonceOffer, AuthRefused).
class Sniffer {
 public:
  void feed(std::span<const std::uint8_t> bytes) {
    deframer_.feed(bytes, [this](const link::FrameView& f) {
      if (f.header.source != link::address::robot(0)) return;
      if (auto s = link::decode_message<link::Status>(f))
        heard.push_back({now_ms(), f.header.destination, *s});
      if (auto o = link::decode_message<link::NonceOffer>(f))
        offers.push_back({now_ms(), f.header.destination, *o});
      if (f.header.type == link::MessageType::kTelemetryPose) telemetry_ms.push_back(now_ms());
      if (auto r = link::decode_message<link::AuthRefused>(f))
        refusals.push_back({now_ms(), f.header.destination, *r});
    });
  }
  std::vector<HeardStatus> heard;
  std::vector<Heard<link::NonceOffer>> offers;
  std::vector<Heard<link::AuthRefused>> refusals;
  std::vector<std::uint64_t> telemetry_ms;  ///< when each TelemetryPose was heard

 private:
  link::Deframer deframer_;
};

/// Writes all of `bytes` to the non-blocking `fd` (waiting for room); false if it failed.
inline bool write_all(int fd, std::span<const std::uint8_t> bytes) {
  if (fd < 0) return false;
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n > 0) {
      bytes = bytes.subspan(static_cast<std::size_t>(n));
      continue;
    }
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, 100) < 0) return false;
  }
  return true;
}

/// The station core on a pty: pump() reads, ticks and writes.
class PtyStation {
 public:
  PtyStation(const std::string& path, std::uint32_t station_id, double heartbeat_hz,
             const std::optional<link::LinkKey>& key = std::nullopt)
      : fd_(ts::test_child::open_port(path)),
        link_(config(station_id, heartbeat_hz, key),
              [this](const lst::LinkEvent& e) { events.push_back(e); }) {
    link_.start(now_ms(), "pty " + path);
    flush();
  }
  ~PtyStation() { go_away(); }
  PtyStation(const PtyStation&) = delete;
  PtyStation& operator=(const PtyStation&) = delete;

  bool ok() const { return fd_ >= 0; }
  lst::StationLink& link() { return link_; }
  const lst::StationLink& link() const { return link_; }
  int fd() const { return fd_; }

  /// Reads what came, ticks, writes what the core sends. A silent station does nothing: no frame
  /// leaves it (as if its link were cut), what comes waits in the pty.
  void pump() {
    if (fd_ < 0 || silent) return;
    std::array<std::uint8_t, 512> buffer{};
    for (;;) {
      const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
      if (n <= 0) break;
      const auto bytes = std::span<const std::uint8_t>(buffer).first(static_cast<std::size_t>(n));
      sniffer_.feed(bytes);
      link_.feed(bytes, now_ms());
    }
    link_.tick(now_ms());
    flush();
  }

  /// A frame from `source` to the robot that the station core would not send.
  template <typename Msg>
  void send_raw(const Msg& msg, std::uint8_t source) {
    std::array<std::uint8_t, link::kMaxWireFrameSize> wire{};
    const auto n = link::encode_message(msg, source, link::address::robot(0), raw_sequence_++, wire);
    ASSERT_TRUE(n.has_value());
    write_bytes(std::span<const std::uint8_t>(wire).first(*n));
  }
  /// A keyed frame from `source` to the robot, tagged under `keys` and `nonce` with `counter`.
  template <typename Msg>
  void send_raw_keyed(const Msg& msg, std::uint8_t source, std::uint32_t counter, std::uint64_t nonce,
                      const link::KeySchedule& keys) {
    std::array<std::uint8_t, link::kMaxWireFrameSize> wire{};
    const auto n =
        link::encode_keyed_message(msg, source, link::address::robot(0), counter, nonce, keys, wire);
    ASSERT_TRUE(n.has_value());
    write_bytes(std::span<const std::uint8_t>(wire).first(*n));
  }
  /// Bytes as they are (a recorded frame, say).
  void write_bytes(std::span<const std::uint8_t> bytes) {
    if (write_all(fd_, bytes)) last_write_ms = now_ms();
  }

  /// Closes the port: the station is gone.
  void go_away() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  template <typename E>
  const E* last_event(const std::function<bool(const E&)>& pred = {}) const {
    for (auto it = events.rbegin(); it != events.rend(); ++it)
      if (const E* e = std::get_if<E>(&*it); e && (!pred || pred(*e))) return e;
    return nullptr;
  }
  /// The robot state this station's core believes.
  std::optional<link::RobotState> state() const { return link_.robot_state(); }
  /// What the robot said on this station's bridge (to anyone).
  const Sniffer& bridge() const { return sniffer_; }

  bool silent = false;
  std::optional<std::uint64_t> last_write_ms;  ///< the last frame written
  std::vector<lst::LinkEvent> events;
  /// Called with every frame the station core writes (COBS-encoded, delimiter included).
  std::function<void(std::span<const std::uint8_t>)> on_write;
  /// Every robot Status heard on this station's bridge, whoever it was addressed to.
  const std::vector<HeardStatus>& heard = sniffer_.heard;

 private:
  static lst::StationLinkConfig config(std::uint32_t station_id, double heartbeat_hz,
                                       const std::optional<link::LinkKey>& key) {
    lst::StationLinkConfig c;
    c.station_id = station_id;
    c.heartbeat_hz = heartbeat_hz;
    if (key) c.key.emplace(*key);
    return c;
  }
  void flush() {
    while (auto frame = link_.poll_transmit()) {
      if (on_write) on_write(*frame);
      write_bytes(*frame);
    }
  }

  int fd_;
  Sniffer sniffer_;
  lst::StationLink link_;
  std::uint8_t raw_sequence_ = 0;
};

/// Pumps the stations (and calls `each`, when given) until pred() or timeout_ms of wall clock.
inline bool drive(const std::vector<PtyStation*>& stations, const std::function<bool()>& pred, int timeout_ms,
                  const std::function<void()>& each = {}) {
  const auto end = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (Clock::now() < end) {
    for (PtyStation* s : stations) s->pump();
    if (each) each();
    if (pred()) return true;
    std::array<pollfd, 4> fds{};
    nfds_t n = 0;
    for (PtyStation* s : stations)
      if (s->fd() >= 0 && !s->silent && n < fds.size()) fds[n++] = {s->fd(), POLLIN, 0};
    ::poll(fds.data(), n, 2);
  }
  return pred();
}

/// trackstation-robot-sim with both links; its two ptys are up when this returns.
struct Sim {
  Child child;
  std::string first, second;
  explicit Sim(const std::vector<std::string>& extra) {
    const std::string stem = (fs::temp_directory_path() / ("ts-two-stations-" + std::to_string(::getpid()) +
                                                           "-" + std::to_string(++count)))
                                 .string();
    first = stem + "-a";
    second = stem + "-b";
    std::vector<std::string> args = {"--link", first, "--second-link", second};
    args.insert(args.end(), extra.begin(), extra.end());
    child = ts::test_child::spawn(TS_ROBOT_SIM, args);
    up = ts::test_child::read_line(child.out, 10000).has_value() &&
         ts::test_child::read_line(child.out, 10000).has_value();
  }
  ~Sim() {
    ::kill(child.pid, SIGTERM);
    ts::test_child::wait_exit(child.pid, 5000);
    ::close(child.out);
    ::close(child.err);
  }
  Sim(const Sim&) = delete;
  Sim& operator=(const Sim&) = delete;
  bool up = false;
  static inline int count = 0;
};

/// The paper's square (Section V) as the upload's wire samples: 2 m sides at 0.1 m/s, instant heading
/// changes, Ts = 0.1 s.
inline std::vector<link::TrajectorySampleWire> paper_square() {
  namespace core = ts::core;
  const core::SegmentPath square{
      {0, 0, 0},
      {core::Straight{0.1, 20}, core::HeadingChange{M_PI / 2}, core::Straight{0.1, 20},
       core::HeadingChange{M_PI / 2}, core::Straight{0.1, 20}, core::HeadingChange{M_PI / 2},
       core::Straight{0.1, 20}}};
  return ts::firmware::testing::wire_samples(core::sample_segments(square, 0.1));
}

/// A takes the robot, uploads the paper square and starts it (the robot 0.5 m right of the start).
inline void take_and_start(PtyStation& a) {
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(drive(
      {&a}, [&] { return a.link().link_state() == lst::LinkState::kUp; }, 20000))
      << "A: no handshake";
  const auto samples = paper_square();
  ASSERT_TRUE(a.link().upload(samples, 100, now_ms()));
  ASSERT_TRUE(drive(
      {&a}, [&] { return a.last_event<lst::events::UploadFinished>() != nullptr; }, 60000));
  ASSERT_TRUE(a.last_event<lst::events::UploadFinished>()->ok)
      << a.last_event<lst::events::UploadFinished>()->reason;
  a.link().start_run(link::trajectory_hash(100, samples), 0.0f, -0.5f, 0.0f, now_ms());
  ASSERT_TRUE(drive(
      {&a}, [&] { return a.state() == link::RobotState::kRunning; }, 20000))
      << "A: not running";
}

/// The two-station tests' sim options: 10 x, the robot 0.5 m right of the start (where take_and_start
/// starts the square) and a failsafe of `failsafe_ms` of wall clock.
inline std::vector<std::string> sim_options(const std::string& failsafe_ms = "3000") {
  return {"--speed", "10", "--initial", "0,-0.5,0", "--failsafe-ms", failsafe_ms};
}

/// What a test of two stations on one robot starts from: the sim (with `options`), station A (holding
/// `a_key`, if any) running the paper square on its first link, then station B (no key) on its
/// second, which `expect_b_refused(a, b)` checks is refused, A still running. B comes up only once A
/// runs, so that its Hello meets an owned robot. Each step asserts: call start() in
/// ASSERT_NO_FATAL_FAILURE.
struct ARunningBRefused {
  void start(const std::vector<std::string>& options, const std::optional<link::LinkKey>& a_key,
             const std::function<void(PtyStation& a, PtyStation& b)>& expect_b_refused) {
    sim.emplace(options);
    ASSERT_TRUE(sim->up);
    a.emplace(sim->first, kIdA, 20, a_key);
    ASSERT_NO_FATAL_FAILURE(take_and_start(*a));
    b.emplace(sim->second, kIdB, 20);
    ASSERT_NO_FATAL_FAILURE(expect_b_refused(*a, *b));
    ASSERT_EQ(a->state(), link::RobotState::kRunning);
  }
  std::optional<Sim> sim;
  std::optional<PtyStation> a, b;  ///< destroyed before the sim
};

/// The robot's last Status to `s` says its run has ended (finished or aborted).
inline bool run_ended(const PtyStation& s) {
  const auto st = s.link().robot_status();
  return st && (st->state == link::RobotState::kFinished || st->state == link::RobotState::kAborted);
}

/// Pumps `stations` until the robot's Status to `a` says the run ended (2 min at most): it must have
/// finished, without a fault.
inline void expect_run_finishes(const std::vector<PtyStation*>& stations, const PtyStation& a) {
  ASSERT_TRUE(drive(
      stations, [&] { return run_ended(a); }, 120000))
      << "A's run did not end";
  EXPECT_EQ(a.link().robot_status()->state, link::RobotState::kFinished);
  EXPECT_EQ(a.link().robot_status()->faults, 0);
}

/// A falls silent in its run while B pumps and calls `b_sends` (B's forged heartbeats): the robot's
/// failsafe must abort the run (the first Status to A since, heard on B's bridge: kAborted for
/// kHeartbeatTimeout) no sooner than `failsafe_ms` after A's last frame and within a margin of 4 s.
inline void expect_failsafe_aborts_silent_a(PtyStation& a, PtyStation& b, std::uint64_t failsafe_ms,
                                            const std::function<void()>& b_sends) {
  const std::uint8_t a_address = a.link().source_address();
  a.silent = true;
  const std::uint64_t silent_from = *a.last_write_ms;
  // The robot's first Status to A since A went silent saying it no longer runs, heard on B's bridge.
  const std::size_t heard_before = b.heard.size();
  auto ended = [&] {
    return std::find_if(b.heard.begin() + static_cast<std::ptrdiff_t>(heard_before), b.heard.end(),
                        [&](const HeardStatus& s) {
                          return s.destination == a_address && s.status.state != link::RobotState::kRunning;
                        });
  };
  ASSERT_TRUE(drive(
      {&b}, [&] { return ended() != b.heard.end(); }, 60000, b_sends))
      << "the run went on";
  const auto h = ended();
  EXPECT_EQ(h->status.state, link::RobotState::kAborted);
  EXPECT_EQ(h->status.faults, link::fault::kHeartbeatTimeout);
  const std::uint64_t after_ms = h->at_ms - silent_from;
  std::printf("A silent from %llu ms, the robot aborted %llu ms later (failsafe %llu ms)\n",
              static_cast<unsigned long long>(silent_from), static_cast<unsigned long long>(after_ms),
              static_cast<unsigned long long>(failsafe_ms));
  // Not before the failsafe's time (the simulator's clock slips behind the wall clock under load,
  // never ahead), and within it plus a margin for a loaded machine; B's heartbeats kept nothing alive.
  EXPECT_GE(after_ms, failsafe_ms - 50);
  EXPECT_LE(after_ms, failsafe_ms + 4000);
}

/// After B's EmergencyStop in A's run: the robot's Status to A says it aborted for it; A still owns the
/// robot, B does not.
inline void expect_emergency_stop_obeyed(PtyStation& a, PtyStation& b) {
  ASSERT_TRUE(drive(
      {&a, &b},
      [&] {
        const auto s = a.link().robot_status();
        return s && s->state != link::RobotState::kRunning;
      },
      30000))
      << "no Status to A saying the run stopped";
  EXPECT_EQ(a.link().robot_status()->state, link::RobotState::kAborted);
  EXPECT_TRUE(a.link().robot_status()->faults & link::fault::kEmergencyStop)
      << a.link().robot_status()->faults;
  EXPECT_EQ(a.link().link_state(), lst::LinkState::kUp);  // A still owns the robot
  EXPECT_NE(b.link().link_state(), lst::LinkState::kUp);
}

}  // namespace ts::test_station
