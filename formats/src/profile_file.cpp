// The robot profile file, version 1 (docs/robot-profile.md).
#include "trackstation/formats/profile_file.hpp"

#include <climits>
#include <cstdio>

#include "json_reader.hpp"

namespace ts::formats {

namespace {

using detail::JsonObject;

/// Reads `key` into `field` when present; `check` is one of JsonObject's range checks.
using Check = double (JsonObject::*)(std::string_view, double) const;
void read_into(const JsonObject& o, std::string_view key, double& field, Check check) {
  if (const std::optional<double> v = o.optional_number(key)) field = (o.*check)(key, *v);
}

// ---- writer -----------------------------------------------------------------------------------

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
          out += buffer;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

class ObjectWriter {
 public:
  explicit ObjectWriter(std::string indent) : indent_(std::move(indent)) {}
  void raw(std::string_view key, const std::string& value) {
    body_ += (body_.empty() ? "" : ",\n") + indent_ + "  \"" + std::string(key) + "\": " + value;
  }
  void number(std::string_view key, double value) { raw(key, detail::number_text(value)); }
  std::string done() const { return "{\n" + body_ + "\n" + indent_ + "}"; }

 private:
  std::string indent_;
  std::string body_;
};

}  // namespace

core::RobotProfile parse_profile_json(const std::string& json_text, const std::string& path) {
  const QByteArray bytes = QByteArray::fromStdString(json_text);
  const JsonObject root(detail::parse_json_object(bytes, path), "$", &path);
  detail::check_format_and_version(root, kProfileFormat, kProfileVersion, "trackstation robot profile");
  root.allow_only({"format", "version", "name", "geometry", "limits", "driver", "encoder", "disturbances"});

  core::RobotProfile p;
  if (const auto name = root.optional_string("name")) {
    if (name->empty()) root.fail("name", "must not be empty");
    p.name = *name;
  }
  if (const auto g = root.optional_object("geometry")) {
    g->allow_only({"wheel_base_m", "wheel_radius_m"});
    read_into(*g, "wheel_base_m", p.geometry.wheel_base_m, &JsonObject::positive);
    read_into(*g, "wheel_radius_m", p.geometry.wheel_radius_m, &JsonObject::positive);
  }
  if (const auto l = root.optional_object("limits")) {
    l->allow_only({"max_wheel_speed_mps", "max_wheel_accel_mps2"});
    read_into(*l, "max_wheel_speed_mps", p.limits.max_wheel_speed_mps, &JsonObject::positive);
    read_into(*l, "max_wheel_accel_mps2", p.limits.max_wheel_accel_mps2, &JsonObject::positive);
  }
  if (const auto d = root.optional_object("driver")) {
    d->allow_only({"kp_v_per_radps", "ki_v_per_rad", "kd_v_s_per_rad", "inner_rate_hz", "supply_v",
                   "motor_gain_radps_per_v", "motor_time_constant_s", "gear_ratio",
                   "speed_filter_time_constant_s"});
    auto& m = p.driver;
    read_into(*d, "kp_v_per_radps", m.kp_v_per_radps, &JsonObject::non_negative);
    read_into(*d, "ki_v_per_rad", m.ki_v_per_rad, &JsonObject::non_negative);
    read_into(*d, "kd_v_s_per_rad", m.kd_v_s_per_rad, &JsonObject::non_negative);
    read_into(*d, "inner_rate_hz", m.inner_rate_hz, &JsonObject::positive);
    read_into(*d, "supply_v", m.supply_v, &JsonObject::positive);
    read_into(*d, "motor_gain_radps_per_v", m.motor_gain_radps_per_v, &JsonObject::positive);
    read_into(*d, "motor_time_constant_s", m.motor_time_constant_s, &JsonObject::positive);
    read_into(*d, "gear_ratio", m.gear_ratio, &JsonObject::positive);
    read_into(*d, "speed_filter_time_constant_s", m.speed_filter_time_constant_s, &JsonObject::positive);
    if (m.kp_v_per_radps == 0.0 && m.ki_v_per_rad == 0.0 && m.kd_v_s_per_rad == 0.0) {
      d->fail_here(
          "kp_v_per_radps, ki_v_per_rad and kd_v_s_per_rad are all zero: the speed loop would do nothing");
    }
  }
  if (const auto e = root.optional_object("encoder")) {
    e->allow_only({"counts_per_motor_rev"});
    if (const auto c = e->optional_integer("counts_per_motor_rev", 1, INT_MAX)) {
      p.encoder.counts_per_motor_rev = static_cast<int>(*c);
    }
  }
  if (const auto s = root.optional_object("disturbances")) {
    s->allow_only({"encoder_noise_counts_std", "wheel_slip_fraction", "wheel_slip_left_extra", "slip_start_s",
                   "slip_end_s"});
    auto& dist = p.disturbances;
    read_into(*s, "encoder_noise_counts_std", dist.encoder_noise_counts_std, &JsonObject::non_negative);
    read_into(*s, "wheel_slip_fraction", dist.wheel_slip_fraction, &JsonObject::fraction);
    read_into(*s, "wheel_slip_left_extra", dist.wheel_slip_left_extra, &JsonObject::fraction);
    read_into(*s, "slip_start_s", dist.slip_start_s, &JsonObject::non_negative);
    read_into(*s, "slip_end_s", dist.slip_end_s, &JsonObject::non_negative);
    if (dist.wheel_slip_fraction + dist.wheel_slip_left_extra >= 1.0) {
      s->fail("wheel_slip_left_extra",
              "wheel_slip_fraction + wheel_slip_left_extra must be < 1 (got " +
                  detail::number_text(dist.wheel_slip_fraction + dist.wheel_slip_left_extra) + ")");
    }
    if (dist.slip_end_s < dist.slip_start_s) {
      s->fail("slip_end_s", "must be >= slip_start_s (" + detail::number_text(dist.slip_start_s) + "), got " +
                                detail::number_text(dist.slip_end_s));
    }
  }
  return p;
}

core::RobotProfile load_profile_file(const std::string& path) {
  const QByteArray bytes = detail::read_file_bytes(path);
  return parse_profile_json(bytes.toStdString(), path);
}

std::string profile_to_json(const core::RobotProfile& profile) {
  const std::string inner = "  ";
  ObjectWriter geometry(inner);
  geometry.number("wheel_base_m", profile.geometry.wheel_base_m);
  geometry.number("wheel_radius_m", profile.geometry.wheel_radius_m);

  ObjectWriter limits(inner);
  limits.number("max_wheel_speed_mps", profile.limits.max_wheel_speed_mps);
  limits.number("max_wheel_accel_mps2", profile.limits.max_wheel_accel_mps2);

  const auto& m = profile.driver;
  ObjectWriter driver(inner);
  driver.number("kp_v_per_radps", m.kp_v_per_radps);
  driver.number("ki_v_per_rad", m.ki_v_per_rad);
  driver.number("kd_v_s_per_rad", m.kd_v_s_per_rad);
  driver.number("inner_rate_hz", m.inner_rate_hz);
  driver.number("supply_v", m.supply_v);
  driver.number("motor_gain_radps_per_v", m.motor_gain_radps_per_v);
  driver.number("motor_time_constant_s", m.motor_time_constant_s);
  driver.number("gear_ratio", m.gear_ratio);
  driver.number("speed_filter_time_constant_s", m.speed_filter_time_constant_s);

  ObjectWriter encoder(inner);
  encoder.raw("counts_per_motor_rev", std::to_string(profile.encoder.counts_per_motor_rev));

  const auto& d = profile.disturbances;
  ObjectWriter disturbances(inner);
  disturbances.number("encoder_noise_counts_std", d.encoder_noise_counts_std);
  disturbances.number("wheel_slip_fraction", d.wheel_slip_fraction);
  disturbances.number("wheel_slip_left_extra", d.wheel_slip_left_extra);
  disturbances.number("slip_start_s", d.slip_start_s);
  disturbances.number("slip_end_s", d.slip_end_s);

  ObjectWriter root("");
  root.raw("format", json_string(kProfileFormat));
  root.raw("version", std::to_string(kProfileVersion));
  root.raw("name", json_string(profile.name));
  root.raw("geometry", geometry.done());
  root.raw("limits", limits.done());
  root.raw("driver", driver.done());
  root.raw("encoder", encoder.done());
  root.raw("disturbances", disturbances.done());
  return root.done() + "\n";
}

}  // namespace ts::formats
