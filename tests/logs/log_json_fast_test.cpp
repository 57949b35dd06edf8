// The reader's in-place fast paths (log_json.hpp: decode_telemetry_fast, decode_header_fast) agree
// with the QJsonDocument path on everything they accept, and hand everything else back.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <QByteArray>
#include <QJsonDocument>
#include <QJsonObject>

#include "trackstation/logs/log_json.hpp"

namespace ts::logs {
namespace {

/// The Qt path, as the reader takes it when the fast path gives up.
std::optional<TelemetryRecord> qt_telemetry(const std::string& json) {
  QJsonParseError error{};
  const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(json), &error);
  if (error.error != QJsonParseError::NoError || !doc.isObject()) return std::nullopt;
  return json::decode_telemetry(doc.object(), 42);
}

std::optional<LogHeader> qt_header(const std::string& json) {
  QJsonParseError error{};
  const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(json), &error);
  if (error.error != QJsonParseError::NoError || !doc.isObject()) return std::nullopt;
  return json::decode_header(doc.object());
}

/// Same bits (so -0 and +0 differ, and NaN equals NaN).
bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b) ||
         (std::isnan(a) && std::isnan(b));
}

void expect_same(const TelemetryRecord& a, const TelemetryRecord& b, const std::string& json) {
  EXPECT_EQ(a.log_time_ns, b.log_time_ns) << json;
  for (const TelemetryField& f : kTelemetryFields)
    EXPECT_TRUE(same_bits(a.*f.member, b.*f.member))
        << f.name << ": " << a.*f.member << " vs " << b.*f.member << " in " << json;
  EXPECT_EQ(a.saturated, b.saturated) << json;
  EXPECT_EQ(a.flags, b.flags) << json;
}

/// The fast path either agrees with Qt or declines; `must_accept`: it must not decline.
void check_telemetry(const std::string& json, bool must_accept = false) {
  const std::optional<TelemetryRecord> fast = json::decode_telemetry_fast(json, 42);
  const std::optional<TelemetryRecord> qt = qt_telemetry(json);
  if (must_accept) {
    ASSERT_TRUE(fast) << json;
  }
  if (!fast) return;  // declined: the reader asks Qt, which has the last word
  ASSERT_TRUE(qt) << "fast path accepted what Qt rejects: " << json;
  expect_same(*fast, *qt, json);
}

double random_double(std::mt19937_64& rng) {
  switch (rng() % 8) {
    case 0:
      return std::bit_cast<double>(rng());  // any bit pattern (NaN/inf are left out by the writer)
    case 1:
      return static_cast<double>(static_cast<std::int64_t>(rng())) / 1024.0;
    case 2:
      return static_cast<double>(static_cast<std::int64_t>(rng() % 2000001) - 1000000);  // integers
    case 3:
      return -0.0;
    case 4:
      return std::numeric_limits<double>::denorm_min() * static_cast<double>(rng() % 1000);
    case 5:
      return std::ldexp(static_cast<double>(rng() % 1000000), static_cast<int>(rng() % 200) - 100);
    default:
      return std::uniform_real_distribution<double>(-10.0, 10.0)(rng);
  }
}

TEST(TelemetryFastPath, AgreesWithQtOnWhatTheWriterWrites) {
  std::mt19937_64 rng(4);
  for (int n = 0; n < 3000; ++n) {
    TelemetryRecord r;
    r.log_time_ns = 42;
    for (const TelemetryField& f : kTelemetryFields) {
      if (std::string(f.name) == "t")
        r.t = std::uniform_real_distribution<double>(0.0, 4000.0)(rng);
      else if (rng() % 5 != 0)
        r.*f.member = random_double(rng);
    }
    if (rng() % 2) r.saturated = rng() % 2 == 0;
    if (rng() % 2) r.flags = static_cast<std::uint32_t>(rng() % 32);
    const std::string json = json::encode(r);
    check_telemetry(json, /*must_accept=*/true);
    if (HasFatalFailure()) return;
  }
}

TEST(TelemetryFastPath, NegativeZeroReadsAsQtReadsIt) {
  // Qt's parser reads -0 and -0.0 as +0: the fast path must too (metrics.json stays byte-identical).
  check_telemetry(R"({"t":-0,"x":-0.0,"y":-0e5})", true);
  const auto r = json::decode_telemetry_fast(R"({"t":-0,"x":-0.0})", 0);
  ASSERT_TRUE(r);
  EXPECT_FALSE(std::signbit(r->t));
  EXPECT_FALSE(std::signbit(r->x));
}

TEST(TelemetryFastPath, OtherShapesAgreeOrAreHandedToQt) {
  const std::vector<std::string> cases = {
      R"({"t":1})",
      R"( { "t" : 1 , "x" : 2.5e-3 , "saturated" : true } )",
      "{\"t\":1,\n\t\"flags\":7}\r\n",
      R"({"x":2,"t":1,"e3":-3})",      // another key order
      R"({"t":1,"unknown":5,"x":2})",  // unknown numeric key: ignored
      R"({"t":1,"unknown":"text"})",   // strings: Qt
      R"({"t":1,"x":{"nested":1}})",   // nesting: Qt
      R"({"t":1,"x":[1,2]})",          // arrays: Qt
      R"({"t":1,"x":null})",           // null: Qt
      R"({"t":1,"x":1,"x":2})",        // duplicate key: Qt (last wins)
      R"({"t":1,"x\u0041":1})",        // escaped key: Qt
      R"({"t":"1"})",                  // t not a number: rejected
      R"({"t":true})",                 // ditto
      R"({"x":1})",                    // no t
      R"({})",
      R"({"t":1,"x":1e400})",  // out of range: Qt rejects
      R"({"t":1,"x":1e-400})",
      R"({"t":1,"x":01})",  // invalid numbers
      R"({"t":1,"x":1.})",
      R"({"t":1,"x":.5})",
      R"({"t":1,"x":+1})",
      R"({"t":1,"x":-})",
      R"({"t":1,"x":nan})",
      R"({"t":1,"x":Infinity})",
      R"({"t":1,"x":1,})",         // trailing comma
      R"({"t":1 "x":1})",          // missing comma
      R"({"t":1}x)",               // trailing garbage
      R"({"t":1)",                 // cut
      R"({"t":1,"saturated":1})",  // a number where a boolean belongs
      R"({"t":1,"x":true})",       // a boolean where a number belongs
      R"({"t":1,"flags":1.5})",    // flags not a plain integer: Qt
      R"({"t":1,"flags":-1})",
      R"({"t":1,"flags":4294967296})",
      R"({"t":1,"flags":1e2})",
      R"({"t":9007199254740993,"x":123456789012345678901234,"y":-9223372036854775808})",
      R"({"t":4.9e-324,"x":2.2250738585072011e-308,"y":1.7976931348623157e308})",
      "{\"t\":1,\"x\xc3\xa9\":1}",             // non-ASCII key: Qt
      std::string("{\"t\":1,\"x\":1\0}", 15),  // NUL
  };
  for (const std::string& json : cases) check_telemetry(json);
  // The plain ones must be taken by the fast path (else it would not be the fast path).
  for (const char* json : {R"({"t":1})", R"( { "t" : 1 , "x" : 2.5e-3 , "saturated" : true } )",
                           R"({"x":2,"t":1,"e3":-3})", R"({"t":1,"unknown":5,"x":2})"})
    check_telemetry(json, true);
  for (const char* json : {R"({"t":1,"x":1,"x":2})", R"({"t":1,"x":1e400})", R"({"t":1,"flags":1.5})",
                           R"({"t":1,"x":1.})", R"({"t":1,"unknown":"text"})"})
    EXPECT_FALSE(json::decode_telemetry_fast(json, 0)) << json;
}

LogHeader header_with(std::vector<TrajectoryPoint> points) {
  LogHeader h;
  h.source = "simulate";
  h.app_version = "0.1.0";
  h.time_base = "simulated";
  h.transport = "ideal";
  h.profile_json = R"({"format":"trackstation.robot_profile","name":"p"})";
  h.gain_mode = "fixed";
  h.gains = {{"k1", 0.8}, {"k2", 3.0}, {"k3", 0.8}};
  h.trajectory_name = "n\"ame";
  h.trajectory_file = "dir/f.json";
  h.trajectory_text = "{\"path\": {\"samples\": [1, 2]}, \"trajectory\": \"\\\\\"}\n";  // keys inside text
  h.sample_time_s = 0.01;
  h.trajectory = std::move(points);
  h.trajectory_hash = "0xdeadbeef";
  h.seed = 3;
  return h;
}

void expect_same_header(const LogHeader& a, const LogHeader& b) {
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.app_version, b.app_version);
  EXPECT_EQ(a.profile_json, b.profile_json);
  EXPECT_EQ(a.gain_mode, b.gain_mode);
  EXPECT_EQ(a.gains, b.gains);
  EXPECT_EQ(a.trajectory_name, b.trajectory_name);
  EXPECT_EQ(a.trajectory_text, b.trajectory_text);
  EXPECT_EQ(a.trajectory_hash, b.trajectory_hash);
  EXPECT_EQ(a.seed, b.seed);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    const TrajectoryPoint& p = a.trajectory[i];
    const TrajectoryPoint& q = b.trajectory[i];
    for (auto m : {&TrajectoryPoint::t_s, &TrajectoryPoint::x_m, &TrajectoryPoint::y_m,
                   &TrajectoryPoint::theta_rad, &TrajectoryPoint::v_mps, &TrajectoryPoint::omega_radps})
      ASSERT_TRUE(same_bits(p.*m, q.*m)) << i << ": " << p.*m << " vs " << q.*m;
  }
}

TEST(HeaderFastPath, AgreesWithQtOnTheTrajectorySamples) {
  std::mt19937_64 rng(9);
  std::vector<TrajectoryPoint> points;
  for (int i = 0; i < 2000; ++i) {
    points.push_back({random_double(rng), random_double(rng), random_double(rng), random_double(rng),
                      random_double(rng), i % 7 == 0 ? kAbsent : random_double(rng)});  // NaN -> null
  }
  for (const auto& pts : {points, std::vector<TrajectoryPoint>{}}) {
    const std::string json = json::encode(header_with(pts));
    const auto fast = json::decode_header_fast(json);
    const auto qt = qt_header(json);
    ASSERT_TRUE(fast);
    ASSERT_TRUE(qt);
    expect_same_header(*fast, *qt);
  }
}

TEST(HeaderFastPath, OtherShapesAreHandedToQt) {
  const std::string good = json::encode(header_with({{0, 1, 2, 3, 4, 5}, {0.1, 1, 2, 3, 4, 5}}));
  ASSERT_TRUE(json::decode_header_fast(good));
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  const std::vector<std::string> declined = {
      replace("[0.1,1,2,3,4,5]", "[0.1,1,2,3,4]"),        // a row of 5: Qt rejects the header
      replace("[0.1,1,2,3,4,5]", "[0.1,1,2,3,4,5,6]"),    // 7
      replace("[0.1,1,2,3,4,5]", "[0.1,1,2,3,4,\"5\"]"),  // a string: NaN in Qt, declined here
      replace("[0.1,1,2,3,4,5]", "[0.1,1,2,3,4,true]"),
      replace("[0.1,1,2,3,4,5]", "{}"),
      replace("[0.1,1,2,3,4,5]", "[0.1,1,2,3,4,1e400]"),
      replace("\"samples\":", "\"samples\":[],\"samples\":"),  // duplicate key
      replace("\"source\"", "\"sour\\u0063e\""),               // escaped key
      good.substr(0, good.size() - 1),                         // cut
      good + "x",
  };
  for (const std::string& json : declined) {
    EXPECT_FALSE(json::decode_header_fast(json)) << json.substr(0, 200);
    // The reader then asks Qt: whatever it says stands (some of these are valid headers for it).
    (void)qt_header(json);
  }
  // Whitespace is fine on both paths.
  std::string spaced = replace("[0.1,1,2,3,4,5]", "[ 0.1 , 1,\n2 ,3,4 , 5 ]");
  const auto fast = json::decode_header_fast(spaced);
  const auto qt = qt_header(spaced);
  ASSERT_TRUE(fast);
  ASSERT_TRUE(qt);
  expect_same_header(*fast, *qt);
}

}  // namespace
}  // namespace ts::logs
