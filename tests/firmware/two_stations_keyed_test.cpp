// Two stations on a keyed robot's radio channel, over trackstation-robot-sim's two ptys (--key-file,
// --link and --second-link): station A holds the robot's key, takes it on an authenticated link and
// runs the paper square; station B, without the key, cannot take it, and its forged frames (unkeyed,
// or keyed under another key, from A's session address) change nothing: the robot refuses them
// (AuthRefused heard on B's bridge) and A's run goes on. B's heartbeats do not keep the run alive when
// A falls silent; B's EmergencyStop stops it. A's recorded StartRun replayed is refused after the run
// (stale counter), after a station restart (bad tag) and after a robot restart (no session). The
// square over the keyed link matches the unkeyed one sample for sample; a wrong key is told clearly.
//
// The stations are the station core on the real pty, on the wall clock (pty_station.hpp). Every wait
// has a generous timeout; the one time bound asserted is the robot's failsafe (with a margin of
// seconds, as two_stations_test.cpp).

#include <sys/stat.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "pty_station.hpp"

namespace {

using namespace ts::test_station;

link::LinkKey test_key(std::uint8_t seed) {
  link::LinkKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(seed * 31u + i * 7u + 1u);
  return k;
}

/// The robot's key file (mode 0600) in the temp directory; removed with the object.
struct KeyFile {
  std::string path;
  explicit KeyFile(const link::LinkKey& key) {
    path = (fs::temp_directory_path() /
            ("ts-two-stations-keyed-" + std::to_string(::getpid()) + "-" + std::to_string(++count) + ".key"))
               .string();
    std::array<char, link::kKeyFileSize> text{};
    EXPECT_TRUE(link::format_key_file(key, text));
    std::ofstream(path, std::ios::binary).write(text.data(), static_cast<std::streamsize>(text.size()));
    ::chmod(path.c_str(), 0600);
  }
  ~KeyFile() { fs::remove(path); }
  KeyFile(const KeyFile&) = delete;
  KeyFile& operator=(const KeyFile&) = delete;
  static inline int count = 0;
};

/// sim_options() with the robot's key file.
std::vector<std::string> keyed_sim(const KeyFile& key, const std::string& failsafe_ms = "3000") {
  std::vector<std::string> options = sim_options(failsafe_ms);
  options.insert(options.end(), {"--key-file", key.path});
  return options;
}

bool handshake_failed(const PtyStation& s) {
  return s.last_event<lst::events::HandshakeFailed>() != nullptr;
}

/// B (no key) on a keyed robot: its Hello is answered with a NonceOffer and its core gives up saying
/// the robot requires a key.
void expect_refused_for_no_key(PtyStation& a, PtyStation& b) {
  ASSERT_TRUE(b.ok());
  ASSERT_TRUE(drive(
      {&a, &b}, [&] { return handshake_failed(b); }, 20000))
      << "B: no handshake failure";
  EXPECT_EQ(b.last_event<lst::events::HandshakeFailed>()->reason,
            "robot 0 requires an authenticated link; no key for it (--key-file)");
  EXPECT_EQ(b.link().auth().failure, lst::AuthFailure::kNoKey);
  EXPECT_NE(b.link().link_state(), lst::LinkState::kUp);
  EXPECT_TRUE(std::any_of(b.bridge().offers.begin(), b.bridge().offers.end(), [](const auto& o) {
    return o.message.station_id == kIdB && o.message.nonce != 0;
  }));
}

/// Whether `s`'s bridge heard, since refusal number `from`, an AuthRefused to `destination` for a
/// frame of `type` with `counter`, for `reason`.
bool refusal_heard(const PtyStation& s, std::size_t from, std::uint8_t destination, link::MessageType type,
                   std::uint32_t counter, link::AuthRefusal reason) {
  const auto& r = s.bridge().refusals;
  return std::any_of(r.begin() + static_cast<std::ptrdiff_t>(from), r.end(), [&](const auto& h) {
    return h.destination == destination && h.message.refused_type == static_cast<std::uint8_t>(type) &&
           h.message.counter == counter && h.message.reason == reason;
  });
}

void expect_authenticated(const PtyStation& a, const link::LinkKey& key) {
  EXPECT_EQ(a.link().auth().state, lst::AuthState::kAuthenticated) << a.link().auth().text;
  EXPECT_EQ(a.link().auth().text, "authenticated link (key check " +
                                      lst::key_check_text(link::KeySchedule(key).check_value()) + ")");
}

// (1) B holds no key: it cannot take the robot, and its forged commands from A's session address,
// unkeyed or keyed under another key, are refused one by one while A's run goes on to its end.
TEST(KeyedTwoStations, StationWithoutTheKeyCannotTakeTheRobotNorForgeItsCommands) {
  const KeyFile key(test_key(1));
  ARunningBRefused ab;
  ASSERT_NO_FATAL_FAILURE(ab.start(keyed_sim(key), test_key(1), expect_refused_for_no_key));
  PtyStation &a = *ab.a, &b = *ab.b;
  expect_authenticated(a, test_key(1));

  const std::uint8_t a_address = a.link().source_address();
  const link::KeySchedule wrong(test_key(99));
  const std::uint64_t guessed_nonce = 0x0123456789abcdefull;
  // Counters far above A's: the robot checks the tag (a counter not above its last would be stale).
  std::uint32_t counter = 0x00f00000u;
  const auto samples = paper_square();
  const std::uint32_t hash = link::trajectory_hash(100, samples);
  link::ParameterValues values;  // the defaults: valid, so only the key stands in the way
  const link::StartRun start{hash, 0.0f, -0.5f, 0.0f};
  struct Forgery {
    const char* what;
    link::MessageType type;
    std::function<std::uint32_t()> send;  // returns the counter the refusal names (0: unkeyed)
  };
  const auto keyed = [&](auto msg) {
    return [&, msg] {
      b.send_raw_keyed(msg, a_address, ++counter, guessed_nonce, wrong);
      return counter;
    };
  };
  const auto unkeyed = [&](auto msg) {
    return [&, msg] {
      b.send_raw(msg, a_address);
      return std::uint32_t{0};
    };
  };
  const std::vector<Forgery> forgeries = {
      {"keyed SetParameters", link::MessageType::kSetParameters, keyed(link::split_parameters(values)[0])},
      {"keyed UploadBegin", link::MessageType::kUploadBegin,
       keyed(link::KeyedUploadBegin{7, static_cast<std::uint16_t>(samples.size()), 100, {}})},
      {"keyed StartRun", link::MessageType::kStart, keyed(start)},
      {"keyed Stop", link::MessageType::kStop, keyed(link::Stop{})},
      {"keyed Heartbeat naming no run", link::MessageType::kHeartbeat, keyed(link::KeyedHeartbeat{1, 0, 0})},
      {"unkeyed SetParameters", link::MessageType::kSetParameters, unkeyed(link::SetParameters{values})},
      {"unkeyed UploadBegin", link::MessageType::kUploadBegin,
       unkeyed(link::UploadBegin{7, static_cast<std::uint16_t>(samples.size()), 100, hash})},
      {"unkeyed StartRun", link::MessageType::kStart, unkeyed(start)},
      {"unkeyed Stop", link::MessageType::kStop, unkeyed(link::Stop{})},
      {"unkeyed Heartbeat", link::MessageType::kHeartbeat, unkeyed(link::Heartbeat{1, 0})},
  };
  for (const Forgery& f : forgeries) {
    // Past the robot's limit of one AuthRefused per 100 ms, so each refusal is heard.
    drive(
        {&a, &b}, [] { return false; }, 150);
    const std::size_t from = b.bridge().refusals.size();
    const std::uint32_t c = f.send();
    const auto reason = c == 0 ? link::AuthRefusal::kKeyRequired : link::AuthRefusal::kBadTag;
    EXPECT_TRUE(drive(
        {&a, &b}, [&] { return refusal_heard(b, from, a_address, f.type, c, reason); }, 5000))
        << f.what << ": no AuthRefused heard";
    EXPECT_EQ(a.state(), link::RobotState::kRunning) << f.what;
  }

  // A's run goes on to its end, A still on its authenticated link.
  ASSERT_NO_FATAL_FAILURE(expect_run_finishes({&a, &b}, a));
  EXPECT_EQ(a.link().link_state(), lst::LinkState::kUp);
  expect_authenticated(a, test_key(1));
  EXPECT_NE(b.link().link_state(), lst::LinkState::kUp);
}

// (2) A goes silent in the run while B heartbeats from A's session address (unkeyed, and keyed
// under another key naming A's run) and from the unowned address: the failsafe aborts the run about
// its timeout after A's last frame.
TEST(KeyedTwoStations, ForgedHeartbeatsDoNotKeepTheRunAlive) {
  constexpr std::uint64_t kFailsafeMs = 1000;  // of wall clock, as two_stations_test.cpp
  const KeyFile key(test_key(2));
  ARunningBRefused ab;
  ASSERT_NO_FATAL_FAILURE(
      ab.start(keyed_sim(key, std::to_string(kFailsafeMs)), test_key(2), expect_refused_for_no_key));
  PtyStation &a = *ab.a, &b = *ab.b;

  const std::uint8_t a_address = a.link().source_address();
  const std::uint32_t run = a.link().run_wanted();
  ASSERT_NE(run, 0u);
  const link::KeySchedule wrong(test_key(98));
  std::uint32_t counter = 0x00f00000u;
  std::uint64_t last_b_heartbeat = 0;
  int kind = 0;
  // One forged heartbeat every 25 ms, the three kinds in turn (each refusal audible: the robot
  // answers at most one per 100 ms of its clock, 10 ms of wall clock at 10 x).
  auto b_heartbeats = [&] {
    const std::uint64_t now = now_ms();
    if (now - last_b_heartbeat < 25) return;
    last_b_heartbeat = now;
    const auto uptime = static_cast<std::uint32_t>(now);
    switch (kind++ % 3) {
      case 0:
        b.send_raw(link::Heartbeat{uptime, 0}, a_address);
        break;
      case 1:
        b.send_raw(link::Heartbeat{uptime, 0}, link::address::kStation);
        break;
      default:
        b.send_raw_keyed(link::KeyedHeartbeat{uptime, 0, run}, a_address, ++counter, 0x5eed5eedull, wrong);
    }
  };
  const std::size_t refusals_before = b.bridge().refusals.size();
  ASSERT_NO_FATAL_FAILURE(expect_failsafe_aborts_silent_a(a, b, kFailsafeMs, b_heartbeats));
  // The forged heartbeats were refused, not ignored unheard.
  const auto& r = b.bridge().refusals;
  EXPECT_TRUE(
      std::any_of(r.begin() + static_cast<std::ptrdiff_t>(refusals_before), r.end(), [&](const auto& x) {
        return x.destination == a_address && x.message.reason == link::AuthRefusal::kBadTag;
      }));
  EXPECT_TRUE(
      std::any_of(r.begin() + static_cast<std::ptrdiff_t>(refusals_before), r.end(),
                  [&](const auto& x) { return x.message.reason == link::AuthRefusal::kKeyRequired; }));
}

// (3) B's EmergencyStop, unkeyed and obeyed from anyone, stops A's keyed run.
TEST(KeyedTwoStations, UnkeyedEmergencyStopStopsTheKeyedRun) {
  const KeyFile key(test_key(3));
  ARunningBRefused ab;
  ASSERT_NO_FATAL_FAILURE(ab.start(keyed_sim(key), test_key(3), expect_refused_for_no_key));
  PtyStation &a = *ab.a, &b = *ab.b;
  b.link().emergency_stop(now_ms());
  expect_emergency_stop_obeyed(a, b);
}

/// The first keyed StartRun `s` writes, as written (recorded by on_write).
struct StartRecorder {
  std::vector<std::uint8_t> bytes;
  std::uint32_t counter = 0;
  void attach(PtyStation& s) {
    s.on_write = [this](std::span<const std::uint8_t> frame) {
      if (!bytes.empty()) return;
      link::Deframer d;
      d.feed(frame, [&](const link::FrameView& f) {
        if (f.keyed && f.header.type == link::MessageType::kStart) {
          bytes.assign(frame.begin(), frame.end());
          counter = f.counter;
        }
      });
    };
  }
};

/// The robot does not run for `ms`: no Status saying so and no telemetry heard on `s`'s bridge (to
/// anyone), and `s`'s core does not believe it either.
bool stays_not_running(PtyStation& s, int ms) {
  const std::size_t from = s.heard.size(), telemetry_from = s.bridge().telemetry_ms.size();
  bool ran = false;
  drive(
      {&s},
      [&] {
        ran = ran || s.state() == link::RobotState::kRunning ||
              s.bridge().telemetry_ms.size() > telemetry_from ||
              std::any_of(s.heard.begin() + static_cast<std::ptrdiff_t>(from), s.heard.end(),
                          [](const HeardStatus& h) { return h.status.state == link::RobotState::kRunning; });
        return ran;
      },
      ms);
  return !ran;
}

/// `s` writes the recorded StartRun again: the robot must refuse it for `reason` (an AuthRefused to
/// `address` heard on s's bridge) and not run it. `step` names the replay in a failure.
void expect_replay_refused(PtyStation& s, const StartRecorder& recorded, std::uint8_t address,
                           link::AuthRefusal reason, const std::string& step) {
  const std::size_t from = s.bridge().refusals.size();
  s.write_bytes(recorded.bytes);
  EXPECT_TRUE(drive(
      {&s},
      [&] { return refusal_heard(s, from, address, link::MessageType::kStart, recorded.counter, reason); },
      5000))
      << "replay " << step << ": no AuthRefused with reason " << static_cast<int>(reason);
  EXPECT_TRUE(stays_not_running(s, 1500)) << "replay " << step << ": the robot ran it";
}

// (4) A's keyed StartRun, recorded as written, replayed: after the run's Stop (stale counter), after a
// station restart (A' with the same key takes the robot: bad tag under its new nonce) and after the
// robot's restart (no session). The robot never runs it; A's own StartRun still does.
TEST(KeyedTwoStations, ReplayedStartRunIsRefusedAfterTheRunAStationRestartAndARobotRestart) {
  const KeyFile key(test_key(4));
  auto sim = std::make_unique<Sim>(keyed_sim(key));
  ASSERT_TRUE(sim->up);
  auto a = std::make_unique<PtyStation>(sim->first, kIdA, 20, test_key(4));
  StartRecorder recorded;
  recorded.attach(*a);
  take_and_start(*a);
  if (HasFatalFailure()) return;
  ASSERT_FALSE(recorded.bytes.empty());
  const std::uint8_t a_address = a->link().source_address();
  auto stop_and_rest = [](PtyStation& s) {
    s.link().stop_run(now_ms());
    ASSERT_TRUE(drive(
        {&s},
        [&] {
          const auto st = s.link().robot_status();
          return st && st->state != link::RobotState::kRunning && !s.link().robot_stopping(now_ms());
        },
        30000))
        << "the run did not stop";
    // At rest: the robot's telemetry (it ramps down after a Stop) has ended 500 ms ago.
    ASSERT_TRUE(drive(
        {&s},
        [&] {
          const auto& t = s.bridge().telemetry_ms;
          return t.empty() || now_ms() - t.back() >= 500;
        },
        30000))
        << "the robot did not come to rest";
  };
  stop_and_rest(*a);
  if (HasFatalFailure()) return;

  // After the run: the counter is not above the last accepted one.
  expect_replay_refused(*a, recorded, a_address, link::AuthRefusal::kStaleCounter, "after the run");
  // The trajectory is still runnable: A's own StartRun runs it.
  a->link().start_run(link::trajectory_hash(100, paper_square()), 0.0f, -0.5f, 0.0f, now_ms());
  ASSERT_TRUE(drive(
      {a.get()}, [&] { return a->state() == link::RobotState::kRunning; }, 20000))
      << "A's own StartRun did not run the trajectory";
  stop_and_rest(*a);
  if (HasFatalFailure()) return;

  // A station restart: A' (same station, same key) takes the robot under a new nonce, at the same
  // session address; the recorded frame's tag is under the old nonce.
  a.reset();
  a = std::make_unique<PtyStation>(sim->first, kIdA, 20, test_key(4));
  ASSERT_TRUE(drive(
      {a.get()}, [&] { return a->link().link_state() == lst::LinkState::kUp; }, 20000))
      << "A': no handshake";
  expect_authenticated(*a, test_key(4));
  ASSERT_EQ(a->link().source_address(), a_address);
  ASSERT_LT(a->link().stats().tx_frames, recorded.counter)
      << "A' already sent more frames than the recorded counter: the replay would be stale, not a bad tag";
  expect_replay_refused(*a, recorded, a_address, link::AuthRefusal::kBadTag, "after a station restart");
  EXPECT_EQ(a->link().link_state(), lst::LinkState::kUp);
  a.reset();

  // A robot restart (robot-sim has no trigger for HostSystem::restart_robot: the process again, with
  // the same key file): no session.
  sim.reset();
  sim = std::make_unique<Sim>(keyed_sim(key));
  ASSERT_TRUE(sim->up);
  const int fd = ts::test_child::open_port(sim->first);
  ASSERT_GE(fd, 0);
  Sniffer heard;
  ASSERT_TRUE(write_all(fd, recorded.bytes));
  const auto end = Clock::now() + std::chrono::seconds(5);
  auto no_session = [&] {
    return std::any_of(heard.refusals.begin(), heard.refusals.end(), [&](const auto& r) {
      return r.destination == a_address && r.message.reason == link::AuthRefusal::kNoSession &&
             r.message.counter == recorded.counter &&
             r.message.refused_type == static_cast<std::uint8_t>(link::MessageType::kStart);
    });
  };
  while (!no_session() && Clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    ::poll(&p, 1, 20);
    std::array<std::uint8_t, 512> buffer{};
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n > 0) heard.feed(std::span<const std::uint8_t>(buffer).first(static_cast<std::size_t>(n)));
  }
  EXPECT_TRUE(no_session()) << "replay after a robot restart: no kNoSession";
  EXPECT_FALSE(std::any_of(heard.heard.begin(), heard.heard.end(), [](const HeardStatus& s) {
    return s.status.state == link::RobotState::kRunning;
  }));
  ::close(fd);
}

/// A station's paired telemetry samples, in order.
std::vector<link::TelemetrySample> telemetry(const PtyStation& s) {
  std::vector<link::TelemetrySample> out;
  for (const lst::LinkEvent& e : s.events)
    if (const auto* t = std::get_if<lst::events::TelemetryPaired>(&e)) out.push_back(t->sample);
  return out;
}

// (5) The paper square on the keyed robot over the authenticated link and on an unkeyed robot over
// the unauthenticated link, at the same settings at once: the same telemetry, sample for sample.
TEST(KeyedTwoStations, PaperSquareOverTheKeyedLinkMatchesTheUnkeyedRunSampleForSample) {
  const KeyFile key(test_key(5));
  Sim keyed(keyed_sim(key));
  Sim plain(sim_options());
  ASSERT_TRUE(keyed.up);
  ASSERT_TRUE(plain.up);
  PtyStation k(keyed.first, kIdA, 20, test_key(5));
  PtyStation u(plain.first, kIdA, 20);
  ASSERT_TRUE(k.ok());
  ASSERT_TRUE(u.ok());
  const std::vector<PtyStation*> both = {&k, &u};
  auto all = [&](const std::function<bool(PtyStation&)>& pred) {
    return std::all_of(both.begin(), both.end(), [&](PtyStation* s) { return pred(*s); });
  };
  ASSERT_TRUE(drive(
      both, [&] { return all([](PtyStation& s) { return s.link().link_state() == lst::LinkState::kUp; }); },
      20000));
  expect_authenticated(k, test_key(5));
  EXPECT_EQ(u.link().auth().state, lst::AuthState::kUnauthenticated);
  const auto samples = paper_square();
  for (PtyStation* s : both) ASSERT_TRUE(s->link().upload(samples, 100, now_ms()));
  ASSERT_TRUE(drive(
      both,
      [&] {
        return all([](PtyStation& s) { return s.last_event<lst::events::UploadFinished>() != nullptr; });
      },
      60000));
  for (PtyStation* s : both) {
    ASSERT_TRUE(s->last_event<lst::events::UploadFinished>()->ok)
        << s->last_event<lst::events::UploadFinished>()->reason;
    s->link().start_run(link::trajectory_hash(100, samples), 0.0f, -0.5f, 0.0f, now_ms());
  }
  ASSERT_TRUE(drive(
      both, [&] { return all([](PtyStation& s) { return run_ended(s); }); }, 120000));
  // The last samples may follow the Status: a moment for them.
  drive(
      both, [] { return false; }, 500);
  for (PtyStation* s : both) {
    EXPECT_EQ(s->link().robot_status()->state, link::RobotState::kFinished);
    EXPECT_EQ(s->link().robot_status()->faults, 0);
  }
  EXPECT_GT(k.link().stats().keyed_frames_sent, 0u);
  EXPECT_EQ(u.link().stats().keyed_frames_sent, 0u);

  const auto tk = telemetry(k), tu = telemetry(u);
  ASSERT_EQ(tk.size(), samples.size());
  ASSERT_EQ(tu.size(), samples.size());
  for (std::size_t i = 0; i < tk.size(); ++i) {
    const link::TelemetrySample &a = tk[i], &b = tu[i];
    SCOPED_TRACE("sample " + std::to_string(i));
    EXPECT_EQ(a.t_ms - tk[0].t_ms, b.t_ms - tu[0].t_ms);
    EXPECT_EQ(a.x_m, b.x_m);
    EXPECT_EQ(a.y_m, b.y_m);
    EXPECT_EQ(a.theta_rad, b.theta_rad);
    EXPECT_EQ(a.ref_x_m, b.ref_x_m);
    EXPECT_EQ(a.ref_y_m, b.ref_y_m);
    EXPECT_EQ(a.ref_theta_rad, b.ref_theta_rad);
    EXPECT_EQ(a.v_cmd_mps, b.v_cmd_mps);
    EXPECT_EQ(a.omega_cmd_radps, b.omega_cmd_radps);
    EXPECT_EQ(a.wheel_left_mps, b.wheel_left_mps);
    EXPECT_EQ(a.wheel_right_mps, b.wheel_right_mps);
    EXPECT_EQ(a.e1_m, b.e1_m);
    EXPECT_EQ(a.e2_m, b.e2_m);
    EXPECT_EQ(a.e3_rad, b.e3_rad);
    EXPECT_EQ(a.flags, b.flags);
    if (HasFailure()) break;  // one sample's differences, not 800
  }
}

// (6) A station with another key is told so, with its key's check value, not left to time out.
TEST(KeyedTwoStations, AWrongKeyIsRefusedWithItsCheckValue) {
  const KeyFile key(test_key(6));
  Sim sim(keyed_sim(key));
  ASSERT_TRUE(sim.up);
  PtyStation s(sim.first, kIdA, 20, test_key(7));
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(drive(
      {&s}, [&] { return handshake_failed(s); }, 20000));
  const std::string check = lst::key_check_text(link::KeySchedule(test_key(7)).check_value());
  ASSERT_NE(check, lst::key_check_text(link::KeySchedule(test_key(6)).check_value()));
  EXPECT_EQ(s.last_event<lst::events::HandshakeFailed>()->reason,
            "the robot refused our key (key check " + check + ")");
  EXPECT_EQ(s.link().auth().state, lst::AuthState::kRefused);
  EXPECT_EQ(s.link().auth().failure, lst::AuthFailure::kKeyRefused);
  EXPECT_NE(s.link().link_state(), lst::LinkState::kUp);
  const auto& r = s.bridge().refusals;
  EXPECT_TRUE(std::any_of(r.begin(), r.end(), [](const auto& x) {
    return x.message.reason == link::AuthRefusal::kBadTag &&
           x.message.refused_type == static_cast<std::uint8_t>(link::MessageType::kHello);
  }));
}

}  // namespace
