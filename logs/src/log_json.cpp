#include "trackstation/logs/log_json.hpp"

#include <cmath>

#include <QByteArray>
#include <QJsonArray>
#include <QJsonDocument>

#include "trackstation/formats/json_writer.hpp"

namespace ts::logs {

const std::vector<TelemetryField> kTelemetryFields = {
    {"t", &TelemetryRecord::t},
    {"x_ref", &TelemetryRecord::x_ref},
    {"y_ref", &TelemetryRecord::y_ref},
    {"theta_ref", &TelemetryRecord::theta_ref},
    {"v_ref", &TelemetryRecord::v_ref},
    {"omega_ref", &TelemetryRecord::omega_ref},
    {"x", &TelemetryRecord::x},
    {"y", &TelemetryRecord::y},
    {"theta", &TelemetryRecord::theta},
    {"v", &TelemetryRecord::v},
    {"omega", &TelemetryRecord::omega},
    {"e1", &TelemetryRecord::e1},
    {"e2", &TelemetryRecord::e2},
    {"e3", &TelemetryRecord::e3},
    {"v_meas", &TelemetryRecord::v_meas},
    {"omega_meas", &TelemetryRecord::omega_meas},
    {"wheel_left_cmd", &TelemetryRecord::wheel_left_cmd},
    {"wheel_right_cmd", &TelemetryRecord::wheel_right_cmd},
    {"wheel_left_meas", &TelemetryRecord::wheel_left_meas},
    {"wheel_right_meas", &TelemetryRecord::wheel_right_meas},
    {"x_true", &TelemetryRecord::x_true},
    {"y_true", &TelemetryRecord::y_true},
    {"theta_true", &TelemetryRecord::theta_true},
    {"k1", &TelemetryRecord::k1},
    {"k2", &TelemetryRecord::k2},
    {"k3", &TelemetryRecord::k3},
};

namespace json {
namespace {

/// A compact JSON object, keys in the order given; non-finite numbers are left out (absent).
class Obj {
 public:
  Obj& num(std::string_view k, double v) {
    if (std::isfinite(v)) key(k) += formats::format_shortest(v);
    return *this;
  }
  Obj& uint(std::string_view k, std::uint64_t v) {
    key(k) += std::to_string(v);
    return *this;
  }
  Obj& str(std::string_view k, std::string_view v) {
    key(k) += formats::json_escape(v);
    return *this;
  }
  Obj& boolean(std::string_view k, bool v) {
    key(k) += v ? "true" : "false";
    return *this;
  }
  /// Already-encoded JSON.
  Obj& raw(std::string_view k, std::string_view json) {
    key(k) += json;
    return *this;
  }
  std::string done() { return out_ + "}"; }

 private:
  std::string& key(std::string_view k) {
    out_ += first_ ? "" : ",";
    first_ = false;
    out_ += formats::json_escape(k);
    out_ += ':';
    return out_;
  }
  std::string out_ = "{";
  bool first_ = true;
};

double number_or_absent(const QJsonObject& o, const char* k) {
  const QJsonValue v = o.value(QLatin1String(k));
  return v.isDouble() ? v.toDouble() : kAbsent;
}

std::string text(const QJsonObject& o, const char* k) {
  return o.value(QLatin1String(k)).toString().toStdString();
}

std::string schema_object(const std::string& title, const std::string& properties,
                          const std::string& required) {
  return R"({"$schema":"https://json-schema.org/draft/2020-12/schema","title":)" +
         formats::json_escape(title) + R"(,"type":"object","properties":{)" + properties +
         "},\"required\":[" + required + "]}";
}

std::string telemetry_schema() {
  std::string props;
  for (const TelemetryField& f : kTelemetryFields) {
    props += formats::json_escape(f.name) + R"(:{"type":"number"},)";
  }
  props += R"("saturated":{"type":"boolean"},"flags":{"type":"integer","minimum":0})";
  return schema_object("trackstation telemetry sample (SI units, radians; simulate CSV columns)", props,
                       R"("t")");
}

}  // namespace

const std::vector<ChannelSpec>& channels() {
  static const std::vector<ChannelSpec> specs = {
      {1, kTopicHeader, "trackstation.Header",
       schema_object("trackstation run header",
                     R"("source":{"type":"string"},"app_version":{"type":"string"},)"
                     R"("firmware_version":{"type":"string"},"time_base":{"type":"string"},)"
                     R"("transport":{"type":"string"},"profile":{"type":"object"},)"
                     R"("controller":{"type":"string"},)"
                     R"("gains":{"type":"object","properties":{"mode":{"type":"string"}}},)"
                     R"("trajectory":{"type":"object","properties":{"name":{"type":"string"},)"
                     R"("file":{"type":"string"},"text":{"type":"string"},"sample_time_s":{"type":"number"},)"
                     R"("hash":{"type":"string"},"samples":{"type":"array","items":{"type":"array",)"
                     R"("items":{"type":"number"},"minItems":6,"maxItems":6}}}},)"
                     R"("seed":{"type":"integer"},"initial_pose":{"type":"object"})",
                     R"("source","app_version","time_base","trajectory")")},
      {2, kTopicTelemetry, "trackstation.Telemetry", telemetry_schema()},
      {3, kTopicRawFrames, "trackstation.RawFrame",
       schema_object("raw link frame (COBS bytes, delimiter included)",
                     R"("t_s":{"type":"number"},"direction":{"type":"string","enum":["rx","tx"]},)"
                     R"("data":{"type":"string","contentEncoding":"base64"},"size":{"type":"integer"})",
                     R"("direction","data")")},
      {4, kTopicEvents, "trackstation.Event",
       schema_object("run event",
                     R"("t_s":{"type":"number"},"kind":{"type":"string"},"text":{"type":"string"})",
                     R"("kind","text")")},
      {5, kTopicLinkStats, "trackstation.LinkStats",
       schema_object("link statistics", R"("t_s":{"type":"number"})", R"("t_s")")},
  };
  return specs;
}

std::string encode(const LogHeader& h) {
  Obj o;
  o.str("source", h.source).str("app_version", h.app_version).str("firmware_version", h.firmware_version);
  o.str("time_base", h.time_base).str("transport", h.transport);
  const QJsonDocument profile = QJsonDocument::fromJson(QByteArray::fromStdString(h.profile_json));
  o.raw("profile", profile.isObject() ? profile.toJson(QJsonDocument::Compact).toStdString() : "{}");
  o.str("controller", h.controller);
  Obj gains;
  gains.str("mode", h.gain_mode);
  for (const auto& [k, v] : h.gains) gains.num(k, v);
  o.raw("gains", gains.done());
  std::string samples = "[";
  for (std::size_t i = 0; i < h.trajectory.size(); ++i) {
    const TrajectoryPoint& p = h.trajectory[i];
    if (i > 0) samples += ',';
    samples += '[';
    const double row[] = {p.t_s, p.x_m, p.y_m, p.theta_rad, p.v_mps, p.omega_radps};
    for (int k = 0; k < 6; ++k) {
      if (k > 0) samples += ',';
      samples += std::isfinite(row[k]) ? formats::format_shortest(row[k]) : "null";
    }
    samples += ']';
  }
  samples += ']';
  Obj traj;
  traj.str("name", h.trajectory_name).str("file", h.trajectory_file).str("text", h.trajectory_text);
  traj.num("sample_time_s", h.sample_time_s).str("hash", h.trajectory_hash);
  traj.str("sample_columns", "t_s,x_m,y_m,theta_rad,v_mps,omega_radps").raw("samples", samples);
  o.raw("trajectory", traj.done());
  if (h.seed) o.uint("seed", *h.seed);
  Obj pose;
  pose.num("x_m", h.initial_x_m).num("y_m", h.initial_y_m).num("theta_rad", h.initial_theta_rad);
  o.raw("initial_pose", pose.done());
  return o.done();
}

std::string encode(const TelemetryRecord& r) {
  Obj o;
  for (const TelemetryField& f : kTelemetryFields) o.num(f.name, r.*f.member);
  if (r.saturated) o.boolean("saturated", *r.saturated);
  if (r.flags) o.uint("flags", *r.flags);
  return o.done();
}

std::string encode(const RawFrameRecord& r) {
  const QByteArray bytes(reinterpret_cast<const char*>(r.bytes.data()),
                         static_cast<qsizetype>(r.bytes.size()));
  Obj o;
  o.num("t_s", static_cast<double>(r.log_time_ns) / 1e9).str("direction", r.direction);
  o.str("data", bytes.toBase64().toStdString()).uint("size", r.bytes.size());
  return o.done();
}

std::string encode(const EventRecord& r) {
  Obj o;
  o.num("t_s", static_cast<double>(r.log_time_ns) / 1e9).str("kind", r.kind).str("text", r.text);
  return o.done();
}

std::string encode(const LinkStatsRecord& r) {
  Obj o;
  o.num("t_s", static_cast<double>(r.log_time_ns) / 1e9);
  for (const auto& [k, v] : r.values) o.num(k, v);
  return o.done();
}

std::optional<LogHeader> decode_header(const QJsonObject& o) {
  if (!o.value("source").isString() || !o.value("trajectory").isObject()) return std::nullopt;
  LogHeader h;
  h.source = text(o, "source");
  h.app_version = text(o, "app_version");
  h.firmware_version = text(o, "firmware_version");
  h.time_base = text(o, "time_base");
  h.transport = text(o, "transport");
  h.profile_json = QJsonDocument(o.value("profile").toObject()).toJson(QJsonDocument::Compact).toStdString();
  if (o.value("controller").isString()) h.controller = text(o, "controller");  // older logs: linear
  const QJsonObject gains = o.value("gains").toObject();
  h.gain_mode = text(gains, "mode");
  for (auto it = gains.begin(); it != gains.end(); ++it) {
    if (it.value().isDouble()) h.gains.emplace_back(it.key().toStdString(), it.value().toDouble());
  }
  const QJsonObject traj = o.value("trajectory").toObject();
  h.trajectory_name = text(traj, "name");
  h.trajectory_file = text(traj, "file");
  h.trajectory_text = text(traj, "text");
  h.sample_time_s = traj.value("sample_time_s").toDouble();
  h.trajectory_hash = text(traj, "hash");
  for (const QJsonValue& row : traj.value("samples").toArray()) {
    const QJsonArray a = row.toArray();
    if (a.size() != 6) return std::nullopt;
    auto at = [&](int i) { return a.at(i).isDouble() ? a.at(i).toDouble() : kAbsent; };
    h.trajectory.push_back({at(0), at(1), at(2), at(3), at(4), at(5)});
  }
  if (o.value("seed").isDouble()) h.seed = static_cast<std::uint64_t>(o.value("seed").toInteger());
  const QJsonObject pose = o.value("initial_pose").toObject();
  h.initial_x_m = number_or_absent(pose, "x_m");
  h.initial_y_m = number_or_absent(pose, "y_m");
  h.initial_theta_rad = number_or_absent(pose, "theta_rad");
  return h;
}

std::optional<TelemetryRecord> decode_telemetry(const QJsonObject& o, std::uint64_t log_time_ns) {
  if (!o.value("t").isDouble()) return std::nullopt;
  TelemetryRecord r;
  r.log_time_ns = log_time_ns;
  for (const TelemetryField& f : kTelemetryFields) r.*f.member = number_or_absent(o, f.name);
  if (o.value("saturated").isBool()) r.saturated = o.value("saturated").toBool();
  if (o.value("flags").isDouble()) r.flags = static_cast<std::uint32_t>(o.value("flags").toInteger());
  return r;
}

std::optional<RawFrameRecord> decode_raw_frame(const QJsonObject& o, std::uint64_t log_time_ns) {
  if (!o.value("data").isString() || !o.value("direction").isString()) return std::nullopt;
  const auto decoded = QByteArray::fromBase64Encoding(o.value("data").toString().toLatin1(),
                                                      QByteArray::AbortOnBase64DecodingErrors);
  if (!decoded) return std::nullopt;
  RawFrameRecord r;
  r.log_time_ns = log_time_ns;
  r.direction = text(o, "direction");
  r.bytes.assign(decoded.decoded.begin(), decoded.decoded.end());
  return r;
}

std::optional<EventRecord> decode_event(const QJsonObject& o, std::uint64_t log_time_ns) {
  if (!o.value("kind").isString()) return std::nullopt;
  return EventRecord{log_time_ns, text(o, "kind"), text(o, "text")};
}

std::optional<LinkStatsRecord> decode_link_stats(const QJsonObject& o, std::uint64_t log_time_ns) {
  LinkStatsRecord r;
  r.log_time_ns = log_time_ns;
  for (auto it = o.begin(); it != o.end(); ++it) {
    if (it.key() == QLatin1String("t_s") || !it.value().isDouble()) continue;
    r.values.emplace_back(it.key().toStdString(), it.value().toDouble());
  }
  return r;
}

}  // namespace json
}  // namespace ts::logs
