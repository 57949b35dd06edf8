// fuzz_messages: every message decoder, behind the CRC ("CRC bypass": the payload goes straight to
// decode, so the fuzzer does not have to forge a CRC-32C to reach it).
//
// Input: byte 0 selects the decoder (kDecoders below, by index modulo their count; not the wire type,
// so one table serves messages and helpers), the rest is the payload. When decode succeeds
// (docs/fuzzing.md):
//   - the payload had exactly kPayloadSize bytes;
//   - encode succeeds into exactly kPayloadSize bytes and fails into one byte less;
//   - the encoding is the input (one encoding per accepted payload) and decodes to an equal message
//     (compared with ==, unless the message holds a NaN, which compares unequal to itself);
//   - sent as a whole frame (encode_message -> Deframer -> decode_message) it arrives equal.
// Two more selectors drive the SI <-> wire telemetry conversions (saturation, NaN -> 0, headings in
// [-pi, pi]) with arbitrary floats, and telemetry_sample on decoded pairs.

#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "fuzz_check.hpp"
#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/link/upload.hpp"
#include "trackstation/link/wire.hpp"

namespace {

using namespace ts::link;
using Bytes = std::span<const std::uint8_t>;

bool same_bytes(Bytes a, Bytes b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end());
}

template <typename Msg>
void round_trip(Bytes payload) {
  static_assert(Msg::kPayloadSize <= kMaxPayloadSize);
  const auto m = Msg::decode(payload);
  if (!m) return;
  FUZZ_CHECK(payload.size() == Msg::kPayloadSize);

  std::array<std::uint8_t, kMaxPayloadSize> buffer{};
  const auto n = m->encode(std::span<std::uint8_t>(buffer).first(Msg::kPayloadSize));
  FUZZ_CHECK(n && *n == Msg::kPayloadSize);
  if constexpr (Msg::kPayloadSize > 0) {
    std::array<std::uint8_t, kMaxPayloadSize> small{};
    FUZZ_CHECK(!m->encode(std::span<std::uint8_t>(small).first(Msg::kPayloadSize - 1)));
  }
  const Bytes encoded = Bytes(buffer).first(*n);
  const auto again = Msg::decode(encoded);
  FUZZ_CHECK(again.has_value());
  FUZZ_CHECK(same_bytes(encoded, payload));
  const bool has_nan = !(*m == *m);
  if (!has_nan) FUZZ_CHECK(*again == *m);

  // The whole serial path: frame, deframe, decode.
  std::array<std::uint8_t, kMaxWireFrameSize> wire{};
  const auto wire_size = encode_message(*m, address::kStation, address::robot(0), 7, wire);
  FUZZ_CHECK(wire_size.has_value());
  Deframer deframer;
  int delivered = 0;
  deframer.feed(Bytes(wire).first(*wire_size), [&](const FrameView& f) {
    ++delivered;
    FUZZ_CHECK(f.header.type == Msg::kType);
    const auto received = decode_message<Msg>(f);
    FUZZ_CHECK(received.has_value());
    if (!has_nan) FUZZ_CHECK(*received == *m);
    FUZZ_CHECK(same_bytes(f.payload, payload));
  });
  FUZZ_CHECK(delivered == 1);
}

// TrajectorySampleWire has fixed-size spans and no length check of its own.
void sample_round_trip(Bytes payload) {
  if (payload.size() != TrajectorySampleWire::kSize) return;
  const auto s = TrajectorySampleWire::decode(payload.first<TrajectorySampleWire::kSize>());
  std::array<std::uint8_t, TrajectorySampleWire::kSize> out{};
  s.encode(out);
  FUZZ_CHECK(same_bytes(out, payload));
  if (s == s) FUZZ_CHECK(TrajectorySampleWire::decode(out) == s);
}

float read_f32(FuzzedDataProvider& in) {
  return std::bit_cast<float>(in.ConsumeIntegral<std::uint32_t>());
}

// telemetry_pose / telemetry_control on arbitrary floats: saturate, NaN -> 0, headings reduced.
void telemetry_conversions(Bytes payload) {
  FuzzedDataProvider in(payload.data(), payload.size());
  TelemetrySample s;
  s.t_ms = in.ConsumeIntegral<std::uint32_t>();
  s.x_m = read_f32(in);
  s.y_m = read_f32(in);
  s.theta_rad = read_f32(in);
  s.ref_x_m = read_f32(in);
  s.ref_y_m = read_f32(in);
  s.ref_theta_rad = read_f32(in);
  s.v_cmd_mps = read_f32(in);
  s.omega_cmd_radps = read_f32(in);
  s.wheel_left_mps = read_f32(in);
  s.wheel_right_mps = read_f32(in);
  s.e1_m = read_f32(in);
  s.e2_m = read_f32(in);
  s.e3_rad = read_f32(in);
  s.flags = in.ConsumeIntegral<std::uint8_t>();

  const TelemetryPose pose = telemetry_pose(s);
  const TelemetryControl control = telemetry_control(s);
  for (const std::int32_t v : {pose.x_mm, pose.y_mm, pose.ref_x_mm, pose.ref_y_mm}) {
    FUZZ_CHECK(v >= -kInt24Max && v <= kInt24Max);
  }
  if (std::isnan(s.x_m)) FUZZ_CHECK(pose.x_mm == 0);
  if (std::isnan(s.v_cmd_mps)) FUZZ_CHECK(control.v_cmd_mmps == 0);
  if (std::isfinite(s.theta_rad)) FUZZ_CHECK(std::abs(pose.theta_mrad) <= 3142);
  if (std::isfinite(s.ref_theta_rad)) FUZZ_CHECK(std::abs(pose.ref_theta_mrad) <= 3142);
  FUZZ_CHECK(pose.t_ms == s.t_ms && control.t_ms == s.t_ms);
  FUZZ_CHECK(pose.flags == s.flags && control.flags == s.flags);

  // What the conversions produce always encodes and decodes back unchanged.
  std::array<std::uint8_t, kMaxPayloadSize> buffer{};
  const auto np = pose.encode(buffer);
  FUZZ_CHECK(np && *np == TelemetryPose::kPayloadSize);
  FUZZ_CHECK(TelemetryPose::decode(Bytes(buffer).first(*np)) == pose);
  const auto nc = control.encode(buffer);
  FUZZ_CHECK(nc && *nc == TelemetryControl::kPayloadSize);
  FUZZ_CHECK(TelemetryControl::decode(Bytes(buffer).first(*nc)) == control);
}

// telemetry_sample on a decoded pose + control pair (any field values): no UB, t_ms and flags kept.
void telemetry_merge(Bytes payload) {
  if (payload.size() != TelemetryPose::kPayloadSize + TelemetryControl::kPayloadSize) return;
  const auto pose = TelemetryPose::decode(payload.first(TelemetryPose::kPayloadSize));
  const auto control = TelemetryControl::decode(payload.subspan(TelemetryPose::kPayloadSize));
  FUZZ_CHECK(control);
  if (!pose) {
    // The only TelemetryPose payload of the right size that decode refuses: an int24 field holding
    // 0x800000 (outside the symmetric +-8388607; see docs/fuzzing.md, Findings).
    const auto int24_at = [&](std::size_t at) {
      return payload[at] == 0x00 && payload[at + 1] == 0x00 && payload[at + 2] == 0x80;
    };
    FUZZ_CHECK(int24_at(4) || int24_at(7) || int24_at(12) || int24_at(15));
    return;
  }
  const TelemetrySample s = telemetry_sample(*pose, *control);
  FUZZ_CHECK(s.t_ms == pose->t_ms);
  FUZZ_CHECK(s.flags == (pose->flags | control->flags));
  FUZZ_CHECK(std::isfinite(s.x_m) && std::isfinite(s.e3_rad));
}

using Decoder = void (*)(Bytes);
constexpr std::array<Decoder, 20> kDecoders = {
    round_trip<Hello>,             // 0
    round_trip<Heartbeat>,         // 1
    round_trip<SetParameters>,     // 2
    round_trip<GetParameters>,     // 3
    round_trip<Parameters>,        // 4
    round_trip<Stop>,              // 5
    round_trip<EmergencyStop>,     // 6
    round_trip<Status>,            // 7
    round_trip<TelemetryPose>,     // 8
    round_trip<TelemetryControl>,  // 9
    round_trip<LinkStats>,         // 10
    round_trip<UploadBegin>,       // 11
    round_trip<UploadChunk>,       // 12
    round_trip<UploadAck>,         // 13
    round_trip<UploadResult>,      // 14
    round_trip<StartRun>,          // 15
    sample_round_trip,             // 16
    telemetry_conversions,         // 17
    telemetry_merge,               // 18
    round_trip<GetStatus>,         // 19
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  kDecoders[data[0] % kDecoders.size()](Bytes(data + 1, size - 1));
  return 0;
}
