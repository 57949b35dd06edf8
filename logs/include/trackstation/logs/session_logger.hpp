#pragma once
// SessionLogger: the log of a live run (trackstation run --log), fed by a link::station::Session and
// its RunProcedure through their existing signals:
//
//   Transport::bytes_received -> split at the 0x00 frame delimiters -> /trackstation/link/raw ("rx")
//   Session::telemetry        -> /trackstation/telemetry (the run CSV's columns, flags)
//   handshake, upload, start, link lost, reconnect, failsafe / emergency-stop flags, done -> events
//   a 1 s timer               -> /trackstation/link/stats (SessionStats)
//   a 100 ms timer            -> LogWriter::flush_if_due (so the 0.2 s flush holds when nothing comes)
//
// The header goes out when the robot's Hello arrives (it carries the firmware version), or at
// finish() when it never did. Times: the injected clock, [ns] of wall clock since the run started.
//
// Thread: the Qt main thread (the Session's). The logger does not own the writer, session or procedure.

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "trackstation/link/station/run_procedure.hpp"
#include "trackstation/link/station/session.hpp"
#include "trackstation/logs/log_records.hpp"
#include "trackstation/logs/log_writer.hpp"

namespace ts::logs {

class SessionLogger {
 public:
  using NsClock = std::function<std::uint64_t()>;
  SessionLogger(LogWriter& writer, link::station::Session& session, link::station::RunProcedure& procedure,
                LogHeader header, std::uint16_t sample_time_ms, NsClock clock);
  ~SessionLogger();
  SessionLogger(const SessionLogger&) = delete;
  SessionLogger& operator=(const SessionLogger&) = delete;

  /// The header (if not written yet), the last link statistics, and LogWriter::close(). Throws
  /// LogError for the first write that failed during the run (the records before it are in the file).
  void finish();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// The link statistics record of the session's counters at `log_time_ns`.
LinkStatsRecord link_stats_record(const link::station::SessionStats& stats, std::uint64_t log_time_ns);

}  // namespace ts::logs
