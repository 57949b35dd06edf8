// The log's fast JSON decoders: telemetry messages and the header's trajectory samples read in
// place (no QJsonDocument per message). nullopt when they cannot decide; the reader then takes
// the QJsonDocument path of log_json.cpp.
#include <charconv>
#include <cmath>
#include <cstring>

#include <QByteArray>
#include <QJsonDocument>

#include "trackstation/core/huge_pages.hpp"
#include "trackstation/logs/log_json.hpp"

namespace ts::logs {
namespace json {

namespace {

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

void skip_ws(const char*& p, const char* end) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
}

/// The end of the JSON number (RFC 8259 grammar) starting at p, or nullptr.
const char* scan_number(const char* p, const char* end) {
  if (p < end && *p == '-') ++p;
  if (p >= end) return nullptr;
  if (*p == '0') {
    ++p;
  } else if (*p >= '1' && *p <= '9') {
    while (p < end && is_digit(*p)) ++p;
  } else {
    return nullptr;
  }
  if (p < end && *p == '.') {
    ++p;
    if (p >= end || !is_digit(*p)) return nullptr;
    while (p < end && is_digit(*p)) ++p;
  }
  if (p < end && (*p == 'e' || *p == 'E')) {
    ++p;
    if (p < end && (*p == '+' || *p == '-')) ++p;
    if (p >= end || !is_digit(*p)) return nullptr;
    while (p < end && is_digit(*p)) ++p;
  }
  return p;
}

constexpr int kSaturatedKey = 100, kFlagsKey = 101, kUnknownKey = -1;

/// The field index of `key` (kTelemetryFields order), kSaturatedKey, kFlagsKey or kUnknownKey.
/// `guess` is the index after the previous key: the writer's order hits it first time.
int telemetry_key(std::string_view key, std::size_t& guess) {
  static const std::vector<std::string_view> names = [] {
    std::vector<std::string_view> v;
    for (const TelemetryField& f : kTelemetryFields) v.emplace_back(f.name);
    return v;
  }();
  const std::size_t n = names.size();
  if (guess < n && key == names[guess]) return static_cast<int>(guess++);
  for (std::size_t i = 0; i < n; ++i) {
    if (key == names[i]) {
      guess = i + 1;
      return static_cast<int>(i);
    }
  }
  if (key == "saturated") return kSaturatedKey;
  if (key == "flags") return kFlagsKey;
  return kUnknownKey;
}

}  // namespace

std::optional<TelemetryRecord> decode_telemetry_fast(std::string_view json, std::uint64_t log_time_ns) {
  const char* p = json.data();
  const char* const end = p + json.size();
  skip_ws(p, end);
  if (p >= end || *p != '{') return std::nullopt;
  ++p;
  skip_ws(p, end);
  TelemetryRecord r;
  r.log_time_ns = log_time_ns;
  std::uint64_t seen = 0;  // known keys, for duplicates (Qt keeps the last one: left to it)
  bool saturated_seen = false, flags_seen = false;
  std::size_t guess = 0;
  for (;;) {
    if (p >= end || *p != '"') return std::nullopt;
    const char* const key_begin = ++p;
    while (p < end && *p != '"') {
      const auto c = static_cast<unsigned char>(*p);
      if (c == '\\' || c < 0x20 || c >= 0x80) return std::nullopt;  // escapes, control, non-ASCII
      ++p;
    }
    if (p >= end) return std::nullopt;
    const std::string_view key(key_begin, static_cast<std::size_t>(p - key_begin));
    ++p;
    skip_ws(p, end);
    if (p >= end || *p != ':') return std::nullopt;
    ++p;
    skip_ws(p, end);
    const int field = telemetry_key(key, guess);
    if (field >= 0 && field < 64) {
      if ((seen >> field) & 1u) return std::nullopt;
      seen |= std::uint64_t{1} << field;
    } else if (field == kSaturatedKey) {
      if (saturated_seen) return std::nullopt;
      saturated_seen = true;
    } else if (field == kFlagsKey) {
      if (flags_seen) return std::nullopt;
      flags_seen = true;
    }
    if (p < end && (*p == 't' || *p == 'f')) {
      bool b = false;
      if (end - p >= 4 && std::memcmp(p, "true", 4) == 0) {
        b = true;
        p += 4;
      } else if (end - p >= 5 && std::memcmp(p, "false", 5) == 0) {
        p += 5;
      } else {
        return std::nullopt;
      }
      if (field == kSaturatedKey) r.saturated = b;  // a boolean elsewhere: not a number, absent
    } else {
      const char* const number_end = scan_number(p, end);
      if (number_end == nullptr) return std::nullopt;  // strings, objects, arrays, null: Qt's path
      if (field == kFlagsKey) {
        // Qt: toInteger() of the number. Here only plain non-negative integers that fit.
        std::uint32_t v = 0;
        const auto [q, ec] = std::from_chars(p, number_end, v);
        if (ec != std::errc() || q != number_end) return std::nullopt;
        r.flags = v;
      } else {
        double v = 0;
        const auto [q, ec] = std::from_chars(p, number_end, v);
        if (ec != std::errc() || q != number_end) return std::nullopt;  // out of range: Qt rejects it
        if (v == 0) v = 0.0;                                            // Qt reads -0 and -0.0 as +0
        if (field >= 0 && field < 64) r.*kTelemetryFields[static_cast<std::size_t>(field)].member = v;
      }
      p = number_end;
    }
    skip_ws(p, end);
    if (p < end && *p == ',') {
      ++p;
      skip_ws(p, end);
      continue;
    }
    if (p < end && *p == '}') {
      ++p;
      break;
    }
    return std::nullopt;
  }
  skip_ws(p, end);
  if (p != end || std::isnan(r.t)) return std::nullopt;
  return r;
}

namespace {

/// Skips a JSON string at p (which is at the opening quote); the end after the closing quote, or
/// nullptr. `escaped` says whether it has a backslash.
const char* skip_string(const char* p, const char* end, bool& escaped) {
  escaped = false;
  if (p >= end || *p != '"') return nullptr;
  for (++p; p < end; ++p) {
    if (*p == '\\') {
      escaped = true;
      if (++p >= end) return nullptr;
    } else if (*p == '"') {
      return p + 1;
    }
  }
  return nullptr;
}

/// Skips one JSON value (structure only: what is inside strings and numbers is Qt's to check later).
const char* skip_value(const char* p, const char* end, int depth = 0) {
  if (p >= end || depth > 256) return nullptr;
  bool escaped = false;
  switch (*p) {
    case '"':
      return skip_string(p, end, escaped);
    case '{':
    case '[': {
      const char close = *p == '{' ? '}' : ']';
      const bool object = *p == '{';
      ++p;
      skip_ws(p, end);
      if (p < end && *p == close) return p + 1;
      for (;;) {
        if (object) {
          p = skip_string(p, end, escaped);
          if (p == nullptr) return nullptr;
          skip_ws(p, end);
          if (p >= end || *p != ':') return nullptr;
          ++p;
          skip_ws(p, end);
        }
        p = skip_value(p, end, depth + 1);
        if (p == nullptr) return nullptr;
        skip_ws(p, end);
        if (p < end && *p == ',') {
          ++p;
          skip_ws(p, end);
          continue;
        }
        if (p < end && *p == close) return p + 1;
        return nullptr;
      }
    }
    default:
      while (p < end && *p != ',' && *p != '}' && *p != ']' && *p != ' ' && *p != '\n' && *p != '\r' &&
             *p != '\t')
        ++p;
      return p;
  }
}

/// Calls on_member(key, value_begin, value_end) for each member of the object at p; the end of the
/// object, or nullptr (also for a key with an escape: its text is not what it means).
template <typename OnMember>
const char* for_each_member(const char* p, const char* end, OnMember&& on_member) {
  skip_ws(p, end);
  if (p >= end || *p != '{') return nullptr;
  ++p;
  skip_ws(p, end);
  if (p < end && *p == '}') return p + 1;
  for (;;) {
    bool escaped = false;
    const char* const key_end = skip_string(p, end, escaped);
    if (key_end == nullptr) return nullptr;
    const std::string_view key(p + 1, static_cast<std::size_t>(key_end - p - 2));
    p = key_end;
    skip_ws(p, end);
    if (p >= end || *p != ':') return nullptr;
    ++p;
    skip_ws(p, end);
    const char* const value_end = skip_value(p, end);
    if (value_end == nullptr) return nullptr;
    if (escaped || !on_member(key, p, value_end)) return nullptr;  // (the writer never escapes keys)
    p = value_end;
    skip_ws(p, end);
    if (p < end && *p == ',') {
      ++p;
      skip_ws(p, end);
      continue;
    }
    if (p < end && *p == '}') return p + 1;
    return nullptr;
  }
}

/// [[t, x, y, theta, v, omega], ...] with numbers or nulls (-> kAbsent), as decode_header reads it.
std::optional<std::vector<TrajectoryPoint>> parse_samples(const char* p, const char* end) {
  std::vector<TrajectoryPoint> out;
  core::reserve_huge(out, static_cast<std::size_t>(end - p) / 40);
  if (p >= end || *p != '[') return std::nullopt;
  ++p;
  skip_ws(p, end);
  if (p < end && *p == ']') return p + 1 == end ? std::optional(std::move(out)) : std::nullopt;
  for (;;) {
    if (p >= end || *p != '[') return std::nullopt;
    ++p;
    double row[6];
    for (int i = 0; i < 6; ++i) {
      skip_ws(p, end);
      if (end - p >= 4 && std::memcmp(p, "null", 4) == 0) {
        row[i] = kAbsent;
        p += 4;
      } else {
        const char* const number_end = scan_number(p, end);
        if (number_end == nullptr) return std::nullopt;
        const auto [q, ec] = std::from_chars(p, number_end, row[i]);
        if (ec != std::errc() || q != number_end) return std::nullopt;
        if (row[i] == 0) row[i] = 0.0;  // Qt reads -0 as +0
        p = number_end;
      }
      skip_ws(p, end);
      if (p >= end || *p != (i < 5 ? ',' : ']')) return std::nullopt;  // exactly 6 per row
      ++p;
    }
    out.push_back({row[0], row[1], row[2], row[3], row[4], row[5]});
    skip_ws(p, end);
    if (p < end && *p == ',') {
      ++p;
      skip_ws(p, end);
      continue;
    }
    if (p < end && *p == ']' && p + 1 == end) return out;
    return std::nullopt;
  }
}

}  // namespace

std::optional<LogHeader> decode_header_fast(std::string_view json) {
  const char* const begin = json.data();
  const char* const end = begin + json.size();
  const char *samples_begin = nullptr, *samples_end = nullptr;
  int trajectories = 0, samples = 0;
  const char* const object_end =
      for_each_member(begin, end, [&](std::string_view key, const char* v, const char* v_end) {
        if (key != "trajectory") return true;
        ++trajectories;
        if (*v != '{') return true;
        return for_each_member(v, v_end, [&](std::string_view k, const char* sv, const char* sv_end) {
                 if (k == "samples") {
                   ++samples;
                   samples_begin = sv;
                   samples_end = sv_end;
                 }
                 return true;
               }) != nullptr;
      });
  if (object_end == nullptr || trajectories != 1 || samples != 1 || *samples_begin != '[')
    return std::nullopt;
  std::optional<std::vector<TrajectoryPoint>> points = parse_samples(samples_begin, samples_end);
  if (!points) return std::nullopt;
  // The rest (small) through Qt, with the samples cut out.
  QByteArray rest;
  rest.reserve(
      static_cast<qsizetype>(json.size() - static_cast<std::size_t>(samples_end - samples_begin) + 2));
  rest.append(begin, static_cast<qsizetype>(samples_begin - begin));
  rest.append("[]");
  rest.append(samples_end, static_cast<qsizetype>(end - samples_end));
  QJsonParseError error{};
  const QJsonDocument doc = QJsonDocument::fromJson(rest, &error);
  if (error.error != QJsonParseError::NoError || !doc.isObject()) return std::nullopt;
  std::optional<LogHeader> h = decode_header(doc.object());
  if (h) h->trajectory = std::move(*points);
  return h;
}

}  // namespace json
}  // namespace ts::logs
