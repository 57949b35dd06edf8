#include "trackstation/link/messages.hpp"

#include <cmath>

#include "trackstation/link/wire.hpp"

namespace ts::link {

namespace {
template <typename Msg>
bool right_size(std::span<const std::uint8_t> in) {
  return in.size() == Msg::kPayloadSize;
}
std::int16_t to_i16(float value, float scale) {
  return static_cast<std::int16_t>(quantize(value, scale, -32767, 32767));
}
// Headings are angles: reduced to [-pi, pi] before quantising (core's reference heading is unwrapped).
// remainder(x, 2 pi) is x itself for |x| <= pi (the quotient rounds to 0, a tie to even): no call then.
std::int16_t heading_mrad(float theta_rad) {
  constexpr float kTwoPi = 6.28318530717958647692f;
  if (std::fabs(theta_rad) <= kTwoPi / 2.0f) return to_i16(theta_rad, 1000.0f);
  return to_i16(std::isfinite(theta_rad) ? std::remainder(theta_rad, kTwoPi) : theta_rad, 1000.0f);
}

/// WireWriter's little-endian fields (i24 saturating the same way) into a buffer whose size was checked
/// once for the whole message: the telemetry encoders, 100 times a second each on the robot.
class CheckedOnceWriter {
 public:
  explicit CheckedOnceWriter(std::uint8_t* out) : p_(out) {}
  void u8(std::uint8_t v) { *p_++ = v; }
  void u16(std::uint16_t v) {
    p_[0] = static_cast<std::uint8_t>(v);
    p_[1] = static_cast<std::uint8_t>(v >> 8);
    p_ += 2;
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) p_[i] = static_cast<std::uint8_t>(v >> (8 * i));
    p_ += 4;
  }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void i24(std::int32_t v) {
    const auto u = static_cast<std::uint32_t>(saturate(v, -kInt24Max, kInt24Max));
    for (int i = 0; i < 3; ++i) p_[i] = static_cast<std::uint8_t>(u >> (8 * i));
    p_ += 3;
  }

 private:
  std::uint8_t* p_;
};
}  // namespace

std::optional<std::size_t> Hello::encode(std::span<std::uint8_t> out) const {
  WireWriter w(out);
  w.u8(protocol_version);
  w.u8(firmware_major);
  w.u8(firmware_minor);
  w.u8(firmware_patch);
  w.u32(capabilities);
  w.u8(robot_id);
  w.u32(station_id);
  w.u8(session_address);
  w.u32(boot_id);
  return w.result();
}

std::optional<Hello> Hello::decode(std::span<const std::uint8_t> in) {
  if (!right_size<Hello>(in)) return std::nullopt;
  WireReader r(in);
  Hello m;
  m.protocol_version = r.u8();
  m.firmware_major = r.u8();
  m.firmware_minor = r.u8();
  m.firmware_patch = r.u8();
  m.capabilities = r.u32();
  m.robot_id = r.u8();
  m.station_id = r.u32();
  m.session_address = r.u8();
  m.boot_id = r.u32();
  if (!r.done()) return std::nullopt;
  return m;
}

std::optional<std::size_t> Heartbeat::encode(std::span<std::uint8_t> out) const {
  WireWriter w(out);
  w.u32(uptime_ms);
  w.u8(last_seen_sequence);
  return w.result();
}

std::optional<Heartbeat> Heartbeat::decode(std::span<const std::uint8_t> in) {
  if (!right_size<Heartbeat>(in)) return std::nullopt;
  WireReader r(in);
  Heartbeat m;
  m.uptime_ms = r.u32();
  m.last_seen_sequence = r.u8();
  if (!r.done()) return std::nullopt;
  return m;
}

std::optional<std::size_t> ParameterValues::encode(std::span<std::uint8_t> out) const {
  WireWriter w(out);
  w.u8(static_cast<std::uint8_t>(gain_mode));
  w.f32(gain_a);
  w.f32(gain_b);
  w.f32(gain_c);
  w.u16(sample_time_ms);
  w.u16(max_wheel_speed_mmps);
  w.u16(max_wheel_accel_mmps2);
  w.u8(static_cast<std::uint8_t>(controller));
  return w.result();
}

std::optional<ParameterValues> ParameterValues::decode(std::span<const std::uint8_t> in) {
  if (!right_size<ParameterValues>(in)) return std::nullopt;
  WireReader r(in);
  ParameterValues m;
  const std::uint8_t mode = r.u8();
  if (mode > static_cast<std::uint8_t>(GainMode::kScheduled)) return std::nullopt;
  m.gain_mode = static_cast<GainMode>(mode);
  m.gain_a = r.f32();
  m.gain_b = r.f32();
  m.gain_c = r.f32();
  m.sample_time_ms = r.u16();
  m.max_wheel_speed_mmps = r.u16();
  m.max_wheel_accel_mmps2 = r.u16();
  const std::uint8_t controller = r.u8();
  if (controller >= kControllerIdCount) return std::nullopt;
  m.controller = static_cast<ControllerId>(controller);
  if (!r.done()) return std::nullopt;
  if (!std::isfinite(m.gain_a) || !std::isfinite(m.gain_b) || !std::isfinite(m.gain_c)) return std::nullopt;
  return m;
}

std::optional<SetParameters> SetParameters::decode(std::span<const std::uint8_t> in) {
  const auto v = ParameterValues::decode(in);
  if (!v) return std::nullopt;
  return SetParameters{*v};
}

std::optional<Parameters> Parameters::decode(std::span<const std::uint8_t> in) {
  const auto v = ParameterValues::decode(in);
  if (!v) return std::nullopt;
  return Parameters{*v};
}

std::optional<std::size_t> Status::encode(std::span<std::uint8_t> out) const {
  WireWriter w(out);
  w.u8(static_cast<std::uint8_t>(state));
  w.u16(faults);
  return w.result();
}

std::optional<Status> Status::decode(std::span<const std::uint8_t> in) {
  if (!right_size<Status>(in)) return std::nullopt;
  WireReader r(in);
  Status m;
  const std::uint8_t state = r.u8();
  if (state > static_cast<std::uint8_t>(RobotState::kFault)) return std::nullopt;
  m.state = static_cast<RobotState>(state);
  m.faults = r.u16();
  if (!r.done()) return std::nullopt;
  return m;
}

std::optional<std::size_t> TelemetryPose::encode(std::span<std::uint8_t> out) const {
  if (out.size() < kPayloadSize) return std::nullopt;
  CheckedOnceWriter w(out.data());
  w.u32(t_ms);
  w.i24(x_mm);  // i24 saturates
  w.i24(y_mm);
  w.i16(theta_mrad);
  w.i24(ref_x_mm);
  w.i24(ref_y_mm);
  w.i16(ref_theta_mrad);
  w.u8(flags);
  return kPayloadSize;
}

std::optional<TelemetryPose> TelemetryPose::decode(std::span<const std::uint8_t> in) {
  if (!right_size<TelemetryPose>(in)) return std::nullopt;
  WireReader r(in);
  TelemetryPose m;
  m.t_ms = r.u32();
  m.x_mm = r.i24();
  m.y_mm = r.i24();
  m.theta_mrad = r.i16();
  m.ref_x_mm = r.i24();
  m.ref_y_mm = r.i24();
  m.ref_theta_mrad = r.i16();
  m.flags = r.u8();
  if (!r.done()) return std::nullopt;
  // The int24 fields are symmetric (+-8388607, what encode writes); 0x800000 is not a valid
  // encoding (found by fuzz_messages: it decoded to a value that re-encodes differently).
  for (const std::int32_t v : {m.x_mm, m.y_mm, m.ref_x_mm, m.ref_y_mm})
    if (v < -kInt24Max) return std::nullopt;
  return m;
}

std::optional<std::size_t> TelemetryControl::encode(std::span<std::uint8_t> out) const {
  if (out.size() < kPayloadSize) return std::nullopt;
  CheckedOnceWriter w(out.data());
  w.u32(t_ms);
  w.i16(v_cmd_mmps);
  w.i16(omega_cmd_mradps);
  w.i16(wheel_left_mmps);
  w.i16(wheel_right_mmps);
  w.i16(e1_mm);
  w.i16(e2_mm);
  w.i16(e3_mrad);
  w.u8(flags);
  return kPayloadSize;
}

std::optional<TelemetryControl> TelemetryControl::decode(std::span<const std::uint8_t> in) {
  if (!right_size<TelemetryControl>(in)) return std::nullopt;
  WireReader r(in);
  TelemetryControl m;
  m.t_ms = r.u32();
  m.v_cmd_mmps = r.i16();
  m.omega_cmd_mradps = r.i16();
  m.wheel_left_mmps = r.i16();
  m.wheel_right_mmps = r.i16();
  m.e1_mm = r.i16();
  m.e2_mm = r.i16();
  m.e3_mrad = r.i16();
  m.flags = r.u8();
  if (!r.done()) return std::nullopt;
  return m;
}

TelemetryPose telemetry_pose(const TelemetrySample& s) {
  TelemetryPose m;
  m.t_ms = s.t_ms;
  m.x_mm = quantize(s.x_m, 1000.0f, -kInt24Max, kInt24Max);
  m.y_mm = quantize(s.y_m, 1000.0f, -kInt24Max, kInt24Max);
  m.theta_mrad = heading_mrad(s.theta_rad);
  m.ref_x_mm = quantize(s.ref_x_m, 1000.0f, -kInt24Max, kInt24Max);
  m.ref_y_mm = quantize(s.ref_y_m, 1000.0f, -kInt24Max, kInt24Max);
  m.ref_theta_mrad = heading_mrad(s.ref_theta_rad);
  m.flags = s.flags;
  return m;
}

TelemetryControl telemetry_control(const TelemetrySample& s) {
  TelemetryControl m;
  m.t_ms = s.t_ms;
  m.v_cmd_mmps = to_i16(s.v_cmd_mps, 1000.0f);
  m.omega_cmd_mradps = to_i16(s.omega_cmd_radps, 1000.0f);
  m.wheel_left_mmps = to_i16(s.wheel_left_mps, 1000.0f);
  m.wheel_right_mmps = to_i16(s.wheel_right_mps, 1000.0f);
  m.e1_mm = to_i16(s.e1_m, 1000.0f);
  m.e2_mm = to_i16(s.e2_m, 1000.0f);
  m.e3_mrad = to_i16(s.e3_rad, 1000.0f);
  m.flags = s.flags;
  return m;
}

TelemetrySample telemetry_sample(const TelemetryPose& pose, const TelemetryControl& control) {
  constexpr float kMilli = 1e-3f;
  TelemetrySample s;
  s.t_ms = pose.t_ms;
  s.x_m = static_cast<float>(pose.x_mm) * kMilli;
  s.y_m = static_cast<float>(pose.y_mm) * kMilli;
  s.theta_rad = static_cast<float>(pose.theta_mrad) * kMilli;
  s.ref_x_m = static_cast<float>(pose.ref_x_mm) * kMilli;
  s.ref_y_m = static_cast<float>(pose.ref_y_mm) * kMilli;
  s.ref_theta_rad = static_cast<float>(pose.ref_theta_mrad) * kMilli;
  s.v_cmd_mps = static_cast<float>(control.v_cmd_mmps) * kMilli;
  s.omega_cmd_radps = static_cast<float>(control.omega_cmd_mradps) * kMilli;
  s.wheel_left_mps = static_cast<float>(control.wheel_left_mmps) * kMilli;
  s.wheel_right_mps = static_cast<float>(control.wheel_right_mmps) * kMilli;
  s.e1_m = static_cast<float>(control.e1_mm) * kMilli;
  s.e2_m = static_cast<float>(control.e2_mm) * kMilli;
  s.e3_rad = static_cast<float>(control.e3_mrad) * kMilli;
  s.flags = static_cast<std::uint8_t>(pose.flags | control.flags);
  return s;
}

std::optional<std::size_t> LinkStats::encode(std::span<std::uint8_t> out) const {
  WireWriter w(out);
  w.u32(frames_station_to_robot);
  w.u32(frames_robot_to_station);
  w.u32(radio_retries);
  w.u32(radio_losses);
  return w.result();
}

std::optional<LinkStats> LinkStats::decode(std::span<const std::uint8_t> in) {
  if (!right_size<LinkStats>(in)) return std::nullopt;
  WireReader r(in);
  LinkStats m;
  m.frames_station_to_robot = r.u32();
  m.frames_robot_to_station = r.u32();
  m.radio_retries = r.u32();
  m.radio_losses = r.u32();
  if (!r.done()) return std::nullopt;
  return m;
}

}  // namespace ts::link
