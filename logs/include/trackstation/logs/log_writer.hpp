#pragma once
// LogWriter: a TrackStation run log in MCAP (https://mcap.dev/spec), unchunked and append-only:
//
//   magic  Header  Schema x5  Channel x5  Message ...  DataEnd(crc)  | Schema x5  Channel x5  Statistics |
//   Footer  magic                                                       ^ summary section
//
// Every record is appended whole, so a file cut at any byte keeps every complete record before the
// cut. The writer flushes to the OS when at least flush_interval_ms of its clock have passed since
// the last flush (checked on every write and by flush_if_due()), and at close(), which writes the
// summary. It never overwrites: create() fails when the path exists.
//
// Thread: one thread at a time. Time: the flush clock is injected (wall ms); message times are
// arguments (the records' log_time_ns).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <QDateTime>
#include <QString>

#include "trackstation/logs/log_records.hpp"

namespace ts::logs {

/// `dir/STEM-YYYYMMDD-HHMMSS-N.mcap` for the first N >= 1 that does not exist (local time `when`).
QString unique_log_path(const QString& dir, const QString& stem, const QDateTime& when);

class LogWriter {
 public:
  using Clock = std::function<std::uint64_t()>;  ///< [ms], monotonic (the flush policy only)

  /// Creates `path` (never an existing file) and writes magic, Header, Schemas and Channels.
  /// Throws LogError naming the file.
  LogWriter(const QString& path, Clock clock, std::uint64_t flush_interval_ms = 200);
  ~LogWriter();  ///< close() if not closed (errors swallowed)
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  void write_header(const LogHeader& header, std::uint64_t log_time_ns);
  void write_telemetry(const TelemetryRecord& record);
  void write_raw_frame(const RawFrameRecord& record);
  void write_event(const EventRecord& record);
  void write_link_stats(const LinkStatsRecord& record);

  /// Flushes when flush_interval_ms have passed since the last flush. Call it from a timer when
  /// records may stop coming (a live run).
  void flush_if_due();
  /// DataEnd, summary, Footer, magic; flush; close. Further writes throw. Throws LogError.
  void close();

  std::uint64_t bytes_written() const;
  std::uint64_t messages_written() const;
  const QString& path() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace ts::logs
