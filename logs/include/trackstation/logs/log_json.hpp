#pragma once
// The messages' JSON (one compact object per message) and the channels' JSON Schemas, as the log
// writer and reader use them (docs/log-format.md).

#include <optional>
#include <string>
#include <string_view>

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

/// The fast path for the telemetry channel (the reader's hot loop): parses `json` in place when it
/// is one flat object of numbers and booleans with plain keys (what the writer writes, in any key
/// order, with any JSON whitespace) and gives exactly what QJsonDocument + decode_telemetry give
/// (numbers correctly rounded, -0 read as 0 like Qt, unknown keys ignored). nullopt when it cannot
/// decide (anything else: strings, nesting, escapes, duplicate keys, a number out of range, invalid
/// JSON, no numeric "t"): the caller then takes the QJsonDocument path, which has the last word.
std::optional<TelemetryRecord> decode_telemetry_fast(std::string_view json, std::uint64_t log_time_ns);

/// The fast path for the header: its trajectory.samples (an hour at 100 Hz is 2 million numbers)
/// parsed in place when every row is 6 numbers or nulls, the rest of the object by QJsonDocument +
/// decode_header; exactly what decode_header of the whole document gives. nullopt when it cannot
/// decide (the samples have another shape, a duplicate "trajectory" or "samples" key, invalid
/// JSON): the caller then parses the whole document with Qt.
std::optional<LogHeader> decode_header_fast(std::string_view json);
std::optional<RawFrameRecord> decode_raw_frame(const QJsonObject& o, std::uint64_t log_time_ns);
std::optional<EventRecord> decode_event(const QJsonObject& o, std::uint64_t log_time_ns);
std::optional<LinkStatsRecord> decode_link_stats(const QJsonObject& o, std::uint64_t log_time_ns);

}  // namespace ts::logs::json
