#pragma once
// The messages' JSON (one compact object per message) and the channels' JSON Schemas. Private.

#include <optional>
#include <string>

#include <QJsonObject>

#include "trackstation/logs/log_records.hpp"

namespace ts::logs::json {

struct ChannelSpec {
  std::uint16_t id;
  const char* topic;
  const char* schema_name;
  std::string schema;  ///< JSON Schema (draft 2020-12) text
};
/// Channels 1..5 (header, telemetry, raw, events, stats); schema id == channel id.
const std::vector<ChannelSpec>& channels();

std::string encode(const LogHeader& header);
std::string encode(const TelemetryRecord& record);
std::string encode(const RawFrameRecord& record);
std::string encode(const EventRecord& record);
std::string encode(const LinkStatsRecord& record);

/// Decoders: nullopt when the object does not have the channel's shape.
std::optional<LogHeader> decode_header(const QJsonObject& o);
std::optional<TelemetryRecord> decode_telemetry(const QJsonObject& o, std::uint64_t log_time_ns);
std::optional<RawFrameRecord> decode_raw_frame(const QJsonObject& o, std::uint64_t log_time_ns);
std::optional<EventRecord> decode_event(const QJsonObject& o, std::uint64_t log_time_ns);
std::optional<LinkStatsRecord> decode_link_stats(const QJsonObject& o, std::uint64_t log_time_ns);

}  // namespace ts::logs::json
