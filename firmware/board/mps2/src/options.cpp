#include "options.hpp"

#include <cstdint>
#include <cstring>
#include <optional>
#include <string_view>

namespace ts::firmware::mps2 {
namespace {

/// A decimal number: [-+]digits[.digits][e[-+]digits]. Correctly rounded for up to 19 significant
/// digits and exponents the powers of ten of which are exact in double (|e| <= 22).
std::optional<double> parse_decimal(std::string_view s) {
  std::size_t i = 0;
  bool negative = false;
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) negative = s[i++] == '-';
  std::uint64_t mantissa = 0;
  int digits = 0, scale = 0;
  bool any = false;
  for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, any = true) {
    if (digits < 19) {
      mantissa = mantissa * 10 + static_cast<std::uint64_t>(s[i] - '0');
      if (mantissa != 0) ++digits;
    } else {
      ++scale;
    }
  }
  if (i < s.size() && s[i] == '.') {
    for (++i; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, any = true) {
      if (digits < 19) {
        mantissa = mantissa * 10 + static_cast<std::uint64_t>(s[i] - '0');
        if (mantissa != 0) ++digits;
        --scale;
      }
    }
  }
  if (!any) return std::nullopt;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool exp_negative = false;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) exp_negative = s[i++] == '-';
    int e = 0;
    bool exp_any = false;
    for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, exp_any = true) {
      if (e < 1000) e = e * 10 + (s[i] - '0');
    }
    if (!exp_any) return std::nullopt;
    scale += exp_negative ? -e : e;
  }
  if (i != s.size() || scale > 22 || scale < -22) return std::nullopt;
  double power = 1.0;
  for (int k = 0; k < (scale < 0 ? -scale : scale); ++k) power *= 10.0;
  const double magnitude =
      scale < 0 ? static_cast<double>(mantissa) / power : static_cast<double>(mantissa) * power;
  return negative ? -magnitude : magnitude;
}

std::optional<std::uint64_t> parse_unsigned(std::string_view s, std::uint64_t max) {
  if (s.empty()) return std::nullopt;
  std::uint64_t v = 0;
  for (const char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
    if (v > max) return std::nullopt;
  }
  return v;
}

/// 1..16 hex digits (either case, no prefix): a 64-bit value.
std::optional<std::uint64_t> parse_hex64(std::string_view s) {
  if (s.empty() || s.size() > 16) return std::nullopt;
  std::uint64_t v = 0;
  for (const char c : s) {
    std::uint64_t d = 0;
    if (c >= '0' && c <= '9') {
      d = static_cast<std::uint64_t>(c - '0');
    } else if (c >= 'a' && c <= 'f') {
      d = static_cast<std::uint64_t>(c - 'a' + 10);
    } else if (c >= 'A' && c <= 'F') {
      d = static_cast<std::uint64_t>(c - 'A' + 10);
    } else {
      return std::nullopt;
    }
    v = v << 4 | d;
  }
  return v;
}

OptionsResult failure(std::string_view option, std::string_view expected, std::string_view got) {
  OptionsResult r;
  r.ok = false;
  append_text(r.message, sizeof r.message, "trackstation-mps2: ");
  append_text(r.message, sizeof r.message, option);
  append_text(r.message, sizeof r.message, ": expected ");
  append_text(r.message, sizeof r.message, expected);
  append_text(r.message, sizeof r.message, ", got '");
  append_text(r.message, sizeof r.message, got);
  append_text(r.message, sizeof r.message, "'\n");
  return r;
}

/// The next space-separated token of s from position i (empty at the end).
std::string_view next_token(std::string_view s, std::size_t& i) {
  while (i < s.size() && s[i] == ' ') ++i;
  const std::size_t start = i;
  while (i < s.size() && s[i] != ' ') ++i;
  return s.substr(start, i - start);
}

}  // namespace

OptionsResult parse_options(const char* line, Mps2Config& config) {
  const std::string_view s(line);
  std::size_t i = 0;
  bool first = true;
  for (std::string_view token = next_token(s, i); !token.empty(); token = next_token(s, i), first = false) {
    if (first && token.substr(0, 2) != "--") continue;  // the program name
    const std::string_view value = next_token(s, i);
    if (token == "--speed") {
      const auto v = parse_unsigned(value, 50);
      if (!v || *v == 0) return failure(token, "an integer 1..50", value);
      config.speed = static_cast<std::uint32_t>(*v);
    } else if (token == "--failsafe-ms") {
      const auto v = parse_unsigned(value, 3'600'000);
      if (!v || *v == 0) return failure(token, "milliseconds 1..3600000", value);
      config.failsafe_timeout_ms = static_cast<std::uint32_t>(*v);
    } else if (token == "--initial") {
      double pose[3] = {};
      std::string_view rest = value;
      bool ok = true;
      for (int k = 0; k < 3 && ok; ++k) {
        const std::size_t comma = rest.find(',');
        const bool last = k == 2;
        if (last != (comma == std::string_view::npos)) {
          ok = false;
          break;
        }
        const auto v = parse_decimal(last ? rest : rest.substr(0, comma));
        ok = v.has_value();
        if (ok) pose[k] = *v;
        if (!last) rest = rest.substr(comma + 1);
      }
      if (!ok) return failure(token, "X,Y,THETA (metres, metres, radians)", value);
      config.initial_pose = core::Pose{pose[0], pose[1], pose[2]};
    } else if (token == "--seed") {
      const auto v = parse_unsigned(value, UINT64_MAX / 10);
      if (!v) return failure(token, "an unsigned integer", value);
      config.seed = *v;
    } else if (token == "--latency-ms") {
      const auto v = parse_unsigned(value, 10'000);
      if (!v) return failure(token, "milliseconds 0..10000", value);
      config.radio_latency_ms = static_cast<std::uint32_t>(*v);
    } else if (token == "--robot-id") {
      const auto v = parse_unsigned(value, 0xEE);
      if (!v) return failure(token, "0..238", value);
      config.robot_id = static_cast<std::uint8_t>(*v);
    } else if (token == "--boot-seed") {
      const auto v = parse_hex64(value);
      if (!v) return failure(token, "1..16 hex digits", value);
      config.boot_seed = *v;
    } else if (token == "--key-file") {
      if (value.empty() || value.size() >= sizeof config.key_file)
        return failure(token, "a host path of 1..159 characters", value);
      std::memcpy(config.key_file, value.data(), value.size());
      config.key_file[value.size()] = '\0';
    } else {
      return failure("option",
                     "--speed, --failsafe-ms, --initial, --seed, --latency-ms, --robot-id, --boot-seed or "
                     "--key-file",
                     token);
    }
  }
  return {};
}

void append_text(char* out, std::size_t size, std::string_view text) {
  std::size_t n = std::strlen(out);
  for (const char c : text) {
    if (n + 1 >= size) break;
    out[n++] = c;
  }
  out[n] = '\0';
}

}  // namespace ts::firmware::mps2
