#include "trackstation/logs/log_writer.hpp"

#include <map>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QLockFile>

#include "trackstation/logs/log_json.hpp"
#include "trackstation/logs/mcap_format.hpp"

namespace ts::logs {

QString unique_log_path(const QString& dir, const QString& stem, const QDateTime& when) {
  const QString stamp = when.toString(QStringLiteral("yyyyMMdd-HHmmss"));
  for (int n = 1;; ++n) {
    const QString path = QDir(dir).filePath(QStringLiteral("%1-%2-%3.mcap").arg(stem, stamp).arg(n));
    if (!QFileInfo::exists(path)) return path;
  }
}

QString log_lock_path(const QString& log_path) {
  return log_path + QStringLiteral(".lock");
}

bool log_is_being_written(const QString& log_path) {
  QLockFile lock(log_lock_path(log_path));
  // Only a lock whose process is gone is stale, however old (a run may last hours).
  lock.setStaleLockTime(0);
  if (lock.tryLock(0)) {
    lock.unlock();  // nobody held it (a stale lock file is removed by tryLock)
    return false;
  }
  // Held, unless the lock file names no process at all (cut before its first line was written).
  qint64 pid = 0;
  QString host, app;
  return lock.error() == QLockFile::LockFailedError && lock.getLockInfo(&pid, &host, &app);
}

struct LogWriter::State {
  explicit State(const QString& log_path) : lock(log_lock_path(log_path)) {}
  QString path;
  QLockFile lock;  // held while the log is open (before the file exists, released after it is closed)
  QFile file;
  Clock clock;
  std::uint64_t flush_interval_ms = 200;
  std::uint64_t last_flush_ms = 0;
  std::uint64_t offset = 0;  // bytes written
  std::uint32_t crc = 0;     // CRC-32 of everything written so far
  std::uint64_t messages = 0;
  std::map<std::uint16_t, std::uint64_t> per_channel;
  std::map<std::uint16_t, std::uint32_t> sequence;
  std::optional<std::uint64_t> start_ns, end_ns;
  bool closed = false;

  std::string name() const { return path.toStdString(); }

  void append(const std::string& bytes) {
    if (closed) throw LogError(name() + ": write after close");
    if (file.write(bytes.data(), static_cast<qint64>(bytes.size())) != static_cast<qint64>(bytes.size()))
      throw LogError(name() + ": write failed at byte " + std::to_string(offset) + ": " +
                     file.errorString().toStdString());
    crc = mcap::crc32_update(crc, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    offset += bytes.size();
  }
  static std::string record(std::uint8_t opcode, const std::string& content) {
    mcap::Out o;
    o.u8(opcode);
    o.u64(content.size());
    o.raw(content);
    return o.bytes;
  }
  void flush() {
    if (!file.flush()) throw LogError(name() + ": flush failed: " + file.errorString().toStdString());
    last_flush_ms = clock();
  }
  void flush_if_due() {
    if (clock() - last_flush_ms >= flush_interval_ms) flush();
  }
  static std::string schema_record(const json::ChannelSpec& c) {
    mcap::Out o;
    o.u16(c.id);
    o.str(c.schema_name);
    o.str("jsonschema");
    o.str(c.schema);
    return record(mcap::kSchema, o.bytes);
  }
  static std::string channel_record(const json::ChannelSpec& c) {
    mcap::Out o;
    o.u16(c.id);
    o.u16(c.id);  // schema id
    o.str(c.topic);
    o.str("json");
    o.u32(0);  // metadata: empty map
    return record(mcap::kChannel, o.bytes);
  }
  void message(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& data) {
    mcap::Out o;
    o.u16(channel);
    o.u32(sequence[channel]++);
    o.u64(log_time_ns);  // log_time
    o.u64(log_time_ns);  // publish_time
    o.raw(data);
    append(record(mcap::kMessage, o.bytes));
    ++messages;
    ++per_channel[channel];
    if (!start_ns || log_time_ns < *start_ns) start_ns = log_time_ns;
    if (!end_ns || log_time_ns > *end_ns) end_ns = log_time_ns;
    flush_if_due();
  }
};

LogWriter::LogWriter(const QString& path, Clock clock, std::uint64_t flush_interval_ms)
    : state_(std::make_unique<State>(path)) {
  State& s = *state_;
  s.path = path;
  s.clock = std::move(clock);
  s.flush_interval_ms = flush_interval_ms;
  s.file.setFileName(path);
  if (QFileInfo::exists(path)) throw LogError(path.toStdString() + ": exists; a log is never overwritten");
  s.lock.setStaleLockTime(0);
  if (!s.lock.tryLock(0)) {
    throw LogError(path.toStdString() + ": cannot lock " + s.lock.fileName().toStdString() +
                   (s.lock.error() == QLockFile::LockFailedError ? std::string(": another process holds it")
                                                                 : std::string(": cannot create it")));
  }
  if (!s.file.open(QIODevice::WriteOnly | QIODevice::NewOnly))
    throw LogError(path.toStdString() + ": cannot create: " + s.file.errorString().toStdString());
  s.append(std::string(mcap::kMagic.begin(), mcap::kMagic.end()));
  mcap::Out header;
  header.str("trackstation");  // profile
  header.str("trackstation ts_logs");
  s.append(State::record(mcap::kHeader, header.bytes));
  for (const auto& c : json::channels()) s.append(State::schema_record(c));
  for (const auto& c : json::channels()) s.append(State::channel_record(c));
  s.flush();
}

LogWriter::~LogWriter() {
  try {
    if (!state_->closed) close();
  } catch (const LogError&) {  // a destructor does not throw; the records before stay readable
  }
}

void LogWriter::write_header(const LogHeader& header, std::uint64_t log_time_ns) {
  state_->message(1, log_time_ns, json::encode(header));
}
void LogWriter::write_telemetry(const TelemetryRecord& r) {
  state_->message(2, r.log_time_ns, json::encode(r));
}
void LogWriter::write_raw_frame(const RawFrameRecord& r) {
  state_->message(3, r.log_time_ns, json::encode(r));
}
void LogWriter::write_event(const EventRecord& r) {
  state_->message(4, r.log_time_ns, json::encode(r));
}
void LogWriter::write_link_stats(const LinkStatsRecord& r) {
  state_->message(5, r.log_time_ns, json::encode(r));
}

void LogWriter::flush_if_due() {
  if (!state_->closed) state_->flush_if_due();
}

void LogWriter::close() {
  State& s = *state_;
  if (s.closed) return;
  mcap::Out data_end;
  data_end.u32(s.crc);  // CRC-32 of every byte before the DataEnd record
  s.append(State::record(mcap::kDataEnd, data_end.bytes));

  const std::uint64_t summary_start = s.offset;
  std::string summary;
  for (const auto& c : json::channels()) summary += State::schema_record(c);
  for (const auto& c : json::channels()) summary += State::channel_record(c);
  mcap::Out stats;
  stats.u64(s.messages);
  stats.u16(static_cast<std::uint16_t>(json::channels().size()));  // schemas
  stats.u32(static_cast<std::uint32_t>(json::channels().size()));  // channels
  stats.u32(0);                                                    // attachments
  stats.u32(0);                                                    // metadata
  stats.u32(0);                                                    // chunks
  stats.u64(s.start_ns.value_or(0));
  stats.u64(s.end_ns.value_or(0));
  stats.u32(static_cast<std::uint32_t>(s.per_channel.size() * 10));  // map: u16 id + u64 count each
  for (const auto& [id, count] : s.per_channel) {
    stats.u16(id);
    stats.u64(count);
  }
  summary += State::record(mcap::kStatistics, stats.bytes);

  // Footer: summary_start, summary_offset_start (0: none), CRC-32 of the summary section and the
  // footer up to (not including) its CRC field.
  mcap::Out footer;
  footer.u8(mcap::kFooter);
  footer.u64(20);
  footer.u64(summary_start);
  footer.u64(0);
  std::uint32_t summary_crc =
      mcap::crc32_update(0, reinterpret_cast<const std::uint8_t*>(summary.data()), summary.size());
  summary_crc = mcap::crc32_update(summary_crc, reinterpret_cast<const std::uint8_t*>(footer.bytes.data()),
                                   footer.bytes.size());
  footer.u32(summary_crc);
  s.append(summary);
  s.append(footer.bytes);
  s.append(std::string(mcap::kMagic.begin(), mcap::kMagic.end()));
  s.flush();
  s.file.close();
  s.closed = true;
  s.lock.unlock();
}

std::uint64_t LogWriter::bytes_written() const {
  return state_->offset;
}
std::uint64_t LogWriter::messages_written() const {
  return state_->messages;
}
const QString& LogWriter::path() const {
  return state_->path;
}

}  // namespace ts::logs
