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
// While the log is open the writer holds a QLockFile beside it, `PATH.lock` (the process id, its
// name and the host inside): log_is_being_written() tells a log some running process is writing from
// one a crash left open (its lock file stays behind, stale, or is gone). docs/log-format.md.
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

/// The lock file a LogWriter holds while `log_path` is open: `log_path + ".lock"`.
QString log_lock_path(const QString& log_path);

/// True when a running process (this one too) holds the lock of `log_path`: a LogWriter has it open.
/// False when nobody does; a lock left by a process that is gone (the same host, by its process id
/// and name; or an earlier boot) is stale and removed here.
bool log_is_being_written(const QString& log_path);

class LogWriter {
 public:
  using Clock = std::function<std::uint64_t()>;  ///< [ms], monotonic (the flush policy only)

  /// Locks `path` (log_lock_path), creates it (never an existing file) and writes magic, Header,
  /// Schemas and Channels. Throws LogError naming the file.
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
  /// DataEnd, summary, Footer, magic; flush; close; unlock. Further writes throw. Throws LogError
  /// (the lock goes with the writer then).
  void close();

  std::uint64_t bytes_written() const;
  std::uint64_t messages_written() const;
  const QString& path() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace ts::logs
