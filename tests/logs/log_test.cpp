// ts_logs: the MCAP writer and reader (docs/log-format.md).

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <QDir>
#include <QFile>
#include <QLockFile>
#include <QProcess>
#include <QTemporaryDir>

#include "trackstation/logs/log_reader.hpp"
#include "trackstation/logs/log_writer.hpp"
#include "trackstation/logs/mcap_format.hpp"

namespace ts::logs {
namespace {

QByteArray read_all(const QString& path) {
  QFile f(path);
  EXPECT_TRUE(f.open(QIODevice::ReadOnly));
  return f.readAll();
}

void write_all(const QString& path, const QByteArray& bytes) {
  QFile f(path);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write(bytes);
}

LogHeader small_header() {
  LogHeader h;
  h.source = "simulate";
  h.app_version = "0.1.0";
  h.time_base = "simulated";
  h.transport = "ideal";
  h.profile_json = R"({"format":"trackstation.robot_profile","version":1,"name":"paper-robot"})";
  h.gain_mode = "fixed";
  h.controller = "nonlinear";
  h.gains = {{"k1", 0.8}, {"k2", 3.0}, {"k3", 0.8}};
  h.trajectory_name = "tiny";
  h.trajectory_file = "tiny.json";
  h.trajectory_text = "{\"format\": \"x\"}\n";
  h.sample_time_s = 0.1;
  h.trajectory = {{0, 0, -0.5, 0, 0.1, 0}, {0.1, 0.01, -0.5, 0, 0.1, 0}};
  h.trajectory_hash = "0x12345678";
  h.seed = 7;
  h.initial_y_m = -0.5;
  return h;
}

TelemetryRecord sample(int k) {
  TelemetryRecord r;
  r.t = k * 0.1;
  r.log_time_ns = static_cast<std::uint64_t>(k) * 100000000ULL;
  for (std::size_t i = 1; i < kTelemetryFields.size(); ++i)
    r.*kTelemetryFields[i].member = 0.1 * k + 1.0 / (3.0 + i);
  r.saturated = k % 2 == 1;
  return r;
}

/// A small log: header, events, 6 telemetry samples, raw frames, link stats; closed.
void write_small_log(const QString& path, std::uint64_t* clock_ms = nullptr, bool close = true) {
  std::uint64_t local = 0;
  std::uint64_t* now = clock_ms ? clock_ms : &local;
  LogWriter w(path, [now] { return *now; });
  w.write_header(small_header(), 0);
  w.write_event({0, "start", "run started"});
  for (int k = 0; k < 6; ++k) {
    w.write_telemetry(sample(k));
    w.write_raw_frame(
        {sample(k).log_time_ns, k % 2 ? "tx" : "rx", {0x03, 0x10, static_cast<std::uint8_t>(k), 0x00}});
  }
  w.write_link_stats({500000000, {{"rx_frames", 12}, {"crc_errors", 0}}});
  w.write_event({600000000, "finished", "done"});
  if (close) w.close();
}

struct RecordSpan {
  std::uint8_t opcode;
  std::size_t begin, end;
};
/// The file's records, walked by opcode + length (only for a well-formed file).
std::vector<RecordSpan> records_of(const QByteArray& bytes) {
  std::vector<RecordSpan> out;
  std::size_t pos = 8;
  while (pos + 9 <= static_cast<std::size_t>(bytes.size()) - 8) {
    mcap::In in(reinterpret_cast<const std::uint8_t*>(bytes.constData()) + pos, 9);
    const std::uint8_t op = in.u8();
    const std::uint64_t len = in.u64();
    out.push_back({op, pos, pos + 9 + static_cast<std::size_t>(len)});
    pos += 9 + static_cast<std::size_t>(len);
  }
  return out;
}

TEST(Crc32, KnownAnswer) {
  const char* text = "123456789";
  EXPECT_EQ(mcap::crc32_update(0, reinterpret_cast<const std::uint8_t*>(text), 9), 0xCBF43926U);
  // Incremental equals one pass.
  const std::uint32_t a = mcap::crc32_update(0, reinterpret_cast<const std::uint8_t*>(text), 4);
  EXPECT_EQ(mcap::crc32_update(a, reinterpret_cast<const std::uint8_t*>(text) + 4, 5), 0xCBF43926U);
}

TEST(LogWriter, RoundTripsEveryRecordType) {
  QTemporaryDir dir;
  const QString path = dir.filePath("a.mcap");
  write_small_log(path);
  const QByteArray bytes = read_all(path);
  ASSERT_GE(bytes.size(), 16);
  EXPECT_EQ(std::memcmp(bytes.constData(), mcap::kMagic.data(), 8), 0);
  EXPECT_EQ(std::memcmp(bytes.constData() + bytes.size() - 8, mcap::kMagic.data(), 8), 0);

  const LogContents c = read_log(path);
  EXPECT_TRUE(c.complete);
  EXPECT_TRUE(c.data_crc_ok);
  EXPECT_TRUE(c.warnings.empty()) << c.warnings.front();
  EXPECT_FALSE(c.truncated_at);
  EXPECT_EQ(c.profile, "trackstation");
  ASSERT_TRUE(c.header);
  const LogHeader h = small_header();
  EXPECT_EQ(c.header->source, h.source);
  EXPECT_EQ(c.header->trajectory, h.trajectory);
  EXPECT_EQ(c.header->trajectory_text, h.trajectory_text);
  EXPECT_EQ(c.header->trajectory_hash, h.trajectory_hash);
  EXPECT_EQ(c.header->seed, h.seed);
  EXPECT_EQ(c.header->gain_mode, "fixed");
  EXPECT_EQ(c.header->controller, "nonlinear");
  EXPECT_EQ(c.header->gains, h.gains);
  EXPECT_NE(c.header->profile_json.find("paper-robot"), std::string::npos);
  ASSERT_EQ(c.telemetry.size(), 6U);
  for (int k = 0; k < 6; ++k) {
    const TelemetryRecord want = sample(k);
    EXPECT_EQ(c.telemetry[k].log_time_ns, want.log_time_ns);
    for (const TelemetryField& f : kTelemetryFields)
      EXPECT_EQ(c.telemetry[k].*f.member, want.*f.member) << f.name;
    EXPECT_EQ(c.telemetry[k].saturated, want.saturated);
    EXPECT_FALSE(c.telemetry[k].flags);
  }
  ASSERT_EQ(c.raw_frames.size(), 6U);
  EXPECT_EQ(c.raw_frames[1].direction, "tx");
  EXPECT_EQ(c.raw_frames[5].bytes, (std::vector<std::uint8_t>{0x03, 0x10, 0x05, 0x00}));
  ASSERT_EQ(c.events.size(), 2U);
  EXPECT_EQ(c.events[1].kind, "finished");
  EXPECT_EQ(c.events[1].log_time_ns, 600000000U);
  ASSERT_EQ(c.link_stats.size(), 1U);
  EXPECT_EQ(c.messages, 1U + 2U + 12U + 1U);
}

TEST(LogWriter, RefusesAnExistingPath) {
  QTemporaryDir dir;
  const QString path = dir.filePath("exists.mcap");
  write_all(path, "keep me");
  try {
    LogWriter w(path, [] { return std::uint64_t{0}; });
    FAIL() << "an existing file was opened";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("exists.mcap: exists"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_all(path), QByteArray("keep me"));
  EXPECT_THROW(LogWriter(dir.filePath("no/such/dir.mcap"), [] { return std::uint64_t{0}; }), LogError);
}

TEST(LogWriter, UniquePathsPerRun) {
  QTemporaryDir dir;
  const QDateTime when(QDate(2026, 12, 14), QTime(18, 30, 5));
  const QString first = unique_log_path(dir.path(), "run", when);
  EXPECT_TRUE(first.endsWith("run-20261214-183005-1.mcap")) << first.toStdString();
  write_small_log(first);
  const QString second = unique_log_path(dir.path(), "run", when);
  EXPECT_TRUE(second.endsWith("run-20261214-183005-2.mcap")) << second.toStdString();
}

TEST(LogWriter, FlushesAfterTheIntervalWithoutClosing) {
  QTemporaryDir dir;
  const QString path = dir.filePath("open.mcap");
  std::uint64_t now = 0;
  LogWriter w(path, [&now] { return now; });
  w.write_header(small_header(), 0);
  w.write_telemetry(sample(0));
  now = 199;
  w.flush_if_due();
  // Nothing forced yet (QFile buffers); after 200 ms of the clock everything is in the file.
  now = 200;
  w.flush_if_due();
  const LogContents c = read_log(path);
  EXPECT_EQ(c.messages, 2U);
  EXPECT_FALSE(c.complete);
  EXPECT_EQ(c.truncated_at, static_cast<std::uint64_t>(read_all(path).size()));
  w.close();
  EXPECT_TRUE(read_log(path).complete);
}

// Regression (issue 13): a second window took the first one's live log for one a crash left open.
// The writer holds a lock beside the log while it is open; only a log nobody holds is a crash.
TEST(LogWriter, HoldsALockBesideTheLogWhileItIsOpen) {
  QTemporaryDir dir;
  const QString path = dir.filePath("live.mcap");
  EXPECT_EQ(log_lock_path(path), path + ".lock");
  EXPECT_FALSE(log_is_being_written(path));  // no log, no lock
  {
    LogWriter w(path, [] { return std::uint64_t{0}; });
    w.write_header(small_header(), 0);
    EXPECT_TRUE(QFile::exists(log_lock_path(path)));
    EXPECT_TRUE(log_is_being_written(path));
    EXPECT_TRUE(log_is_being_written(path));  // asking does not take it away
    w.close();
    EXPECT_FALSE(QFile::exists(log_lock_path(path)));
    EXPECT_FALSE(log_is_being_written(path));
  }
  // A writer that is destroyed without close() (an exception unwinding) releases it too.
  const QString other = dir.filePath("unwound.mcap");
  {
    LogWriter w(other, [] { return std::uint64_t{0}; });
  }
  EXPECT_FALSE(QFile::exists(log_lock_path(other)));
  EXPECT_FALSE(log_is_being_written(other));
}

TEST(LogWriter, ALockLeftByAProcessThatIsGoneIsStale) {
  QTemporaryDir dir;
  const QString path = dir.filePath("crashed.mcap");
  write_small_log(path);
  // A lock as a killed writer leaves it: this process's lock file with the id of a process that
  // has exited (and been reaped).
  QProcess gone;
  gone.start("true", {});
  ASSERT_TRUE(gone.waitForStarted());
  const qint64 dead_pid = gone.processId();
  ASSERT_TRUE(gone.waitForFinished());
  QByteArray contents;
  {
    QLockFile sample(dir.filePath("sample.lock"));
    ASSERT_TRUE(sample.tryLock(0));
    contents = read_all(dir.filePath("sample.lock"));
  }
  const qsizetype eol = contents.indexOf('\n');
  ASSERT_GT(eol, 0);
  write_all(log_lock_path(path), QByteArray::number(dead_pid) + contents.mid(eol));
  EXPECT_FALSE(log_is_being_written(path));
  EXPECT_FALSE(QFile::exists(log_lock_path(path)));  // removed as stale
  // A lock file that names no process (empty, unreadable) is no live writer either.
  write_all(log_lock_path(path), "");
  EXPECT_FALSE(log_is_being_written(path));
}

TEST(LogReader, TruncationAtEveryByteKeepsEveryCompleteRecord) {
  QTemporaryDir dir;
  const QString path = dir.filePath("full.mcap");
  write_small_log(path);
  const QByteArray full = read_all(path);
  const std::vector<RecordSpan> spans = records_of(full);
  ASSERT_GT(spans.size(), 20U);
  for (qsizetype cut = 0; cut < full.size(); ++cut) {
    const QByteArray part = full.left(cut);
    if (cut < 8) {
      EXPECT_THROW(read_log_bytes(part, "cut.mcap"), LogError) << cut;
      continue;
    }
    const LogContents c = read_log_bytes(part, "cut.mcap");
    std::uint64_t records = 0, messages = 0;
    std::optional<std::size_t> cut_record;
    for (const RecordSpan& s : spans) {
      if (s.end <= static_cast<std::size_t>(cut)) {
        ++records;
        messages += s.opcode == mcap::kMessage;
      } else if (s.begin < static_cast<std::size_t>(cut) && !cut_record) {
        cut_record = s.begin;
      }
    }
    ASSERT_EQ(c.records, records) << "cut at " << cut;
    ASSERT_EQ(c.messages, messages) << "cut at " << cut;
    ASSERT_EQ(c.skipped_bytes, 0U) << "cut at " << cut;
    ASSERT_FALSE(c.complete) << cut;
    ASSERT_FALSE(c.warnings.empty()) << cut;
    ASSERT_TRUE(c.truncated_at) << cut;
    if (cut_record) {
      EXPECT_EQ(*c.truncated_at, *cut_record) << cut;
      EXPECT_NE(c.warnings.back().find("byte " + std::to_string(*cut_record)), std::string::npos)
          << c.warnings.back();
    }
    EXPECT_EQ(c.telemetry.size() + c.raw_frames.size() + c.events.size() + c.link_stats.size() +
                  (c.header ? 1U : 0U),
              messages);
  }
}

TEST(LogReader, CorruptedMiddleIsSkippedCountedAndTheRestRecovered) {
  QTemporaryDir dir;
  const QString path = dir.filePath("full.mcap");
  write_small_log(path);
  const QByteArray full = read_all(path);
  const std::vector<RecordSpan> spans = records_of(full);
  // Damage 40 bytes starting inside the third telemetry message.
  std::size_t telemetry_seen = 0, start = 0;
  for (const RecordSpan& s : spans) {
    if (s.opcode != mcap::kMessage) continue;
    mcap::In in(reinterpret_cast<const std::uint8_t*>(full.constData()) + s.begin + 9, 2);
    if (in.u16() == 2 && ++telemetry_seen == 3) {
      start = s.begin + 12;
      break;
    }
  }
  ASSERT_GT(start, 0U);
  const std::size_t end = start + 40;
  QByteArray damaged = full;
  for (std::size_t i = start; i < end; ++i) damaged[static_cast<qsizetype>(i)] = static_cast<char>(0xFF);
  std::uint64_t lost = 0, lost_telemetry = 0;
  for (const RecordSpan& s : spans) {
    if (s.end > start && s.begin < end) {
      ++lost;
      mcap::In in(reinterpret_cast<const std::uint8_t*>(full.constData()) + s.begin + 9, 2);
      lost_telemetry += s.opcode == mcap::kMessage && in.u16() == 2;
    }
  }
  const LogContents c = read_log_bytes(damaged, "damaged.mcap");
  EXPECT_EQ(c.skipped_regions, 1U);
  EXPECT_GE(c.skipped_bytes, end - start);
  EXPECT_EQ(c.records, spans.size() - lost);
  EXPECT_EQ(c.telemetry.size(), 6U - lost_telemetry);
  EXPECT_EQ(c.telemetry.back().t, sample(5).t);
  EXPECT_EQ(c.events.size(), 2U);
  EXPECT_EQ(c.link_stats.size(), 1U);
  ASSERT_FALSE(c.warnings.empty());
  EXPECT_NE(c.warnings.front().find("damaged.mcap: skipped"), std::string::npos) << c.warnings.front();
  EXPECT_TRUE(c.complete);
}

/// Bitwise equal doubles (NaN == NaN: absent columns).
bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

/// Everything read_log gives, field by field.
void expect_same_contents(const LogContents& a, const LogContents& b, const std::string& where) {
  ASSERT_EQ(a.records, b.records) << where;
  ASSERT_EQ(a.messages, b.messages) << where;
  ASSERT_EQ(a.complete, b.complete) << where;
  ASSERT_EQ(a.data_crc_ok, b.data_crc_ok) << where;
  ASSERT_EQ(a.truncated_at, b.truncated_at) << where;
  ASSERT_EQ(a.skipped_bytes, b.skipped_bytes) << where;
  ASSERT_EQ(a.skipped_regions, b.skipped_regions) << where;
  ASSERT_EQ(a.warnings, b.warnings) << where;
  ASSERT_EQ(a.profile, b.profile) << where;
  ASSERT_EQ(a.header.has_value(), b.header.has_value()) << where;
  if (a.header) {
    EXPECT_EQ(a.header->source, b.header->source) << where;
    EXPECT_EQ(a.header->trajectory_text, b.header->trajectory_text) << where;
    EXPECT_EQ(a.header->gains, b.header->gains) << where;
    EXPECT_EQ(a.header->trajectory, b.header->trajectory) << where;
  }
  ASSERT_EQ(a.telemetry.size(), b.telemetry.size()) << where;
  for (std::size_t i = 0; i < a.telemetry.size(); ++i) {
    const TelemetryRecord &x = a.telemetry[i], &y = b.telemetry[i];
    EXPECT_EQ(x.log_time_ns, y.log_time_ns) << where;
    for (const TelemetryField& f : kTelemetryFields)
      EXPECT_TRUE(same_bits(x.*f.member, y.*f.member)) << where;
    EXPECT_EQ(x.saturated, y.saturated) << where;
    EXPECT_EQ(x.flags, y.flags) << where;
  }
  ASSERT_EQ(a.raw_frames.size(), b.raw_frames.size()) << where;
  for (std::size_t i = 0; i < a.raw_frames.size(); ++i)
    EXPECT_EQ(a.raw_frames[i].bytes, b.raw_frames[i].bytes);
  ASSERT_EQ(a.events.size(), b.events.size()) << where;
  for (std::size_t i = 0; i < a.events.size(); ++i) EXPECT_EQ(a.events[i].text, b.events[i].text) << where;
  ASSERT_EQ(a.link_stats.size(), b.link_stats.size()) << where;
}

TEST(LogReader, ThreadsReadExactlyWhatOneThreadReads) {
  // The telemetry and header decoded ahead on worker threads (ReadOptions) must not change anything,
  // also not for a cut-off or damaged log: every cut, and a damaged byte at every third offset.
  QTemporaryDir dir;
  const QString path = dir.filePath("full.mcap");
  write_small_log(path);
  const QByteArray full = read_all(path);
  const ReadOptions one{1, 0}, two{2, 0}, three{3, 0};
  expect_same_contents(read_log(path, one), read_log(path, two), "whole file");
  for (qsizetype cut = 8; cut <= full.size(); ++cut) {
    const QByteArray part = full.left(cut);
    expect_same_contents(read_log_bytes(part, "cut.mcap", one), read_log_bytes(part, "cut.mcap", two),
                         "cut at " + std::to_string(cut));
  }
  const char values[] = {'\xFF', '0', '\x05'};  // junk, a digit (the JSON may stay valid), the Message opcode
  for (qsizetype at = 8; at < full.size(); at += 3) {  // every third byte (the test's time)
    QByteArray damaged = full;
    damaged[at] = values[at / 3 % 3];
    expect_same_contents(read_log_bytes(damaged, "damaged.mcap", one),
                         read_log_bytes(damaged, "damaged.mcap", at % 2 ? two : three),
                         "byte " + std::to_string(at) + " = " + std::to_string(int(values[at / 3 % 3])));
  }
}

TEST(LogReader, NotMcapAndUnreadableFilesGiveAClearError) {
  QTemporaryDir dir;
  const QString text = dir.filePath("notes.txt");
  write_all(text, "t,x,y\n0,0,0\n");
  auto message_of = [](const QString& path) {
    try {
      read_log(path);
    } catch (const LogError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message_of(text), text.toStdString() + ": not an MCAP file: no MCAP magic at byte 0");
  const QString empty = dir.filePath("empty.mcap");
  write_all(empty, "");
  EXPECT_EQ(message_of(empty), empty.toStdString() + ": not an MCAP file: empty");
  EXPECT_EQ(message_of(dir.filePath("missing.mcap")),
            dir.filePath("missing.mcap").toStdString() + ": no such file");
  EXPECT_EQ(message_of(dir.path()), dir.path().toStdString() + ": not a regular file");
}

}  // namespace
}  // namespace ts::logs
