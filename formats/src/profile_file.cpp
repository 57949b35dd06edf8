// The robot profile file, version 1 (docs/robot-profile.md).
#include "trackstation/formats/profile_file.hpp"

#include <climits>
#include <cstdio>

#include "trackstation/formats/json_reader.hpp"
#include "trackstation/formats/json_writer.hpp"

namespace ts::formats {

namespace {

using detail::JsonObject;

/// Reads `key` into `field` when present; `check` is one of JsonObject's range checks.
using Check = double (JsonObject::*)(std::string_view, double) const;
void read_into(const JsonObject& o, std::string_view key, double& field, Check check) {
  if (const std::optional<double> v = o.optional_number(key)) field = (o.*check)(key, *v);
}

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
  JsonWriter j;
  j.begin_object();
  j.key("format").value(kProfileFormat);
  j.key("version").value(kProfileVersion);
  j.key("name").value(profile.name);
  j.key("geometry").begin_object();
  j.key("wheel_base_m").value(profile.geometry.wheel_base_m);
  j.key("wheel_radius_m").value(profile.geometry.wheel_radius_m);
  j.end_object();
  j.key("limits").begin_object();
  j.key("max_wheel_speed_mps").value(profile.limits.max_wheel_speed_mps);
  j.key("max_wheel_accel_mps2").value(profile.limits.max_wheel_accel_mps2);
  j.end_object();
  const auto& m = profile.driver;
  j.key("driver").begin_object();
  j.key("kp_v_per_radps").value(m.kp_v_per_radps);
  j.key("ki_v_per_rad").value(m.ki_v_per_rad);
  j.key("kd_v_s_per_rad").value(m.kd_v_s_per_rad);
  j.key("inner_rate_hz").value(m.inner_rate_hz);
  j.key("supply_v").value(m.supply_v);
  j.key("motor_gain_radps_per_v").value(m.motor_gain_radps_per_v);
  j.key("motor_time_constant_s").value(m.motor_time_constant_s);
  j.key("gear_ratio").value(m.gear_ratio);
  j.key("speed_filter_time_constant_s").value(m.speed_filter_time_constant_s);
  j.end_object();
  j.key("encoder").begin_object();
  j.key("counts_per_motor_rev").value(profile.encoder.counts_per_motor_rev);
  j.end_object();
  const auto& d = profile.disturbances;
  j.key("disturbances").begin_object();
  j.key("encoder_noise_counts_std").value(d.encoder_noise_counts_std);
  j.key("wheel_slip_fraction").value(d.wheel_slip_fraction);
  j.key("wheel_slip_left_extra").value(d.wheel_slip_left_extra);
  j.key("slip_start_s").value(d.slip_start_s);
  j.key("slip_end_s").value(d.slip_end_s);
  j.end_object();
  j.end_object();
  return j.str();
}

}  // namespace ts::formats
