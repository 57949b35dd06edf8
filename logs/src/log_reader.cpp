#include "trackstation/logs/log_reader.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <exception>
#include <map>
#include <system_error>
#include <thread>

#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>

#include "trackstation/core/huge_pages.hpp"
#include "trackstation/logs/log_json.hpp"
#include "trackstation/logs/mcap_format.hpp"

namespace ts::logs {
namespace {

/// What one record at an offset turned out to be.
enum class Parse { kOk, kIncomplete, kInvalid };

constexpr std::size_t kNone = static_cast<std::size_t>(-1);

struct Record {
  std::uint8_t opcode = 0;
  std::uint64_t begin = 0, end = 0;  // [begin, end) in the file, prefix included
};

/// One decoded message, applied to the contents only once the record is accepted.
struct Decoded {
  std::uint16_t channel = 0;
  std::optional<LogHeader> header;
  std::optional<TelemetryRecord> telemetry;
  std::size_t predecoded = kNone;  ///< the telemetry is Predecoded::records[predecoded]
  bool predecoded_header = false;  ///< the header is Predecoded::header
  std::optional<RawFrameRecord> raw;
  std::optional<EventRecord> event;
  std::optional<LinkStatsRecord> stats;
  std::uint16_t new_channel = 0, new_schema = 0;
  std::string header_profile, header_library;
  std::optional<std::uint32_t> data_crc;
  std::optional<std::uint64_t> stats_messages;
};

enum class Topic : std::uint8_t { kHeader, kTelemetry, kRawFrames, kEvents, kLinkStats, kOther };

bool writer_opcode(std::uint8_t op) {
  return op == mcap::kSchema || op == mcap::kChannel || op == mcap::kMessage || op == mcap::kDataEnd ||
         op == mcap::kStatistics || op == mcap::kFooter;
}
bool known_opcode(std::uint8_t op) {
  return op >= mcap::kHeader && op <= mcap::kDataEnd;
}

/// A message payload parsed by Qt, in place (no copy): nullopt unless it is one JSON object.
std::optional<QJsonObject> json_object(std::string_view payload) {
  QJsonParseError error{};
  const QJsonDocument doc = QJsonDocument::fromJson(
      QByteArray::fromRawData(payload.data(), static_cast<qsizetype>(payload.size())), &error);
  if (error.error != QJsonParseError::NoError || !doc.isObject()) return std::nullopt;
  return doc.object();
}

/// A telemetry message's JSON as decode_message reads it: the fast path, else Qt's.
std::optional<TelemetryRecord> decode_telemetry_payload(std::string_view payload, std::uint64_t log_time) {
  std::optional<TelemetryRecord> r = json::decode_telemetry_fast(payload, log_time);
  if (r) return r;
  const std::optional<QJsonObject> o = json_object(payload);
  return o ? json::decode_telemetry(*o, log_time) : std::nullopt;
}

/// The header message's JSON as decode_message reads it: the fast path, else Qt's.
std::optional<LogHeader> decode_header_payload(std::string_view payload) {
  std::optional<LogHeader> h = json::decode_header_fast(payload);
  if (h) return h;
  const std::optional<QJsonObject> o = json_object(payload);
  return o ? json::decode_header(*o) : std::nullopt;
}

/// A Message record's fixed fields after the prefix: channel u16, sequence u32, log and publish
/// time u64.
constexpr std::size_t kMessageFields = 22;

/// Telemetry decoded ahead of the reading pass, on several threads: the records a cheap scan of
/// the record chain (opcodes and lengths, from the start to the first damage) found on the
/// telemetry channel, each decoded from its bytes alone, so the reading pass takes the result for a
/// record at a listed offset exactly as if it decoded it there (and decodes anything else itself).
/// The first header message (an hour's 360,000-point trajectory) and the data section's CRC up to
/// the DataEnd the scan found are computed on the threads too.
struct Predecoded {
  std::vector<std::uint64_t> offsets;    ///< record starts, ascending
  std::vector<TelemetryRecord> records;  ///< decoded, for offsets[i]
  std::vector<std::uint8_t> ok;          ///< 0: the JSON is not a telemetry sample
  std::uint64_t header_at = 0;           ///< the first header message's record start (0: none)
  std::optional<LogHeader> header;       ///< decoded from it (nullopt: not a header)
  std::uint64_t data_end = 0;            ///< the DataEnd record's start (0: none found)
  std::uint32_t data_crc = 0;            ///< the CRC of [0, data_end)

  /// The index of the record starting at `pos`, or kNone.
  std::size_t find(std::uint64_t pos) const {
    const auto it = std::lower_bound(offsets.begin(), offsets.end(), pos);
    return it != offsets.end() && *it == pos ? static_cast<std::size_t>(it - offsets.begin()) : kNone;
  }
};

/// Scans the chain of records from the magic on and decodes its telemetry (and its first header
/// message) on `threads` threads, the caller's included. The scan stops at the first record that is
/// not a known opcode with a length that fits: what lies beyond is left to the reading pass.
Predecoded predecode(const std::uint8_t* data, std::uint64_t size, unsigned threads) {
  Predecoded pre;
  std::vector<std::uint16_t> telemetry_channels, header_channels;
  const auto has = [](const std::vector<std::uint16_t>& ids, std::uint16_t id) {
    return std::find(ids.begin(), ids.end(), id) != ids.end();
  };
  std::uint64_t pos = mcap::kMagic.size();
  while (size - pos >= mcap::kRecordPrefix) {
    const std::uint8_t op = data[pos];
    const std::uint64_t length = mcap::read_le(data + pos + 1, 8);
    if (!known_opcode(op) || length > size - pos - mcap::kRecordPrefix) break;
    const std::uint8_t* content = data + pos + mcap::kRecordPrefix;
    if (op == mcap::kChannel) {
      mcap::In in(content, static_cast<std::size_t>(length));
      const std::uint16_t id = in.u16();
      in.u16();
      const std::string topic = in.str();
      if (in.ok() && topic == kTopicTelemetry) telemetry_channels.push_back(id);
      if (in.ok() && topic == kTopicHeader) header_channels.push_back(id);
    } else if (op == mcap::kMessage && length >= kMessageFields) {
      const auto channel = static_cast<std::uint16_t>(mcap::read_le(content, 2));
      if (has(telemetry_channels, channel)) pre.offsets.push_back(pos);
      if (pre.header_at == 0 && has(header_channels, channel)) pre.header_at = pos;
    } else if (op == mcap::kDataEnd) {
      pre.data_end = pos;
      break;
    } else if (op == mcap::kFooter) {
      break;
    }
    pos += mcap::kRecordPrefix + length;
  }

  const auto payload = [&](std::uint64_t at) {  // of the (complete) Message record at `at`
    const std::uint64_t length = mcap::read_le(data + at + 1, 8);
    return std::string_view(reinterpret_cast<const char*>(data + at + mcap::kRecordPrefix + kMessageFields),
                            static_cast<std::size_t>(length - kMessageFields));
  };
  const std::size_t n = pre.offsets.size();
  core::reserve_huge(pre.records, n);
  pre.records.resize(n);
  pre.ok.resize(n);
  constexpr std::size_t kChunk = 4096;
  std::atomic<std::size_t> next_chunk{0};
  const auto decode_chunks = [&] {
    for (;;) {
      const std::size_t begin = next_chunk.fetch_add(1) * kChunk;
      if (begin >= n) return;
      for (std::size_t i = begin; i < std::min(n, begin + kChunk); ++i) {
        const std::uint64_t log_time = mcap::read_le(data + pre.offsets[i] + mcap::kRecordPrefix + 6, 8);
        std::optional<TelemetryRecord> r = decode_telemetry_payload(payload(pre.offsets[i]), log_time);
        if (r) pre.records[i] = std::move(*r);
        pre.ok[i] = r.has_value();
      }
    }
  };
  // Thread 0 (the caller) starts with the header, thread 1 with the CRC, then all take chunks.
  std::vector<std::exception_ptr> errors(threads);
  const auto work = [&](unsigned w) {
    try {
      if (w == 0 && pre.header_at > 0) pre.header = decode_header_payload(payload(pre.header_at));
      if (w == 1 && pre.data_end > 0)
        pre.data_crc = mcap::crc32_update(0, data, static_cast<std::size_t>(pre.data_end));
      decode_chunks();
    } catch (...) {
      errors[w] = std::current_exception();
    }
  };
  std::vector<std::thread> workers;
  for (unsigned w = 1; w < threads; ++w) {
    try {
      workers.emplace_back(work, w);
    } catch (const std::system_error&) {  // no thread to be had: fewer take the chunks
      break;
    }
  }
  if (workers.empty() && pre.data_end > 0)  // the CRC's thread did not start
    pre.data_crc = mcap::crc32_update(0, data, static_cast<std::size_t>(pre.data_end));
  work(0);
  for (std::thread& t : workers) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return pre;
}

class Reader {
 public:
  Reader(const QByteArray& bytes, std::string name, const ReadOptions& options)
      : data_(reinterpret_cast<const std::uint8_t*>(bytes.constData())),
        size_(static_cast<std::uint64_t>(bytes.size())),
        name_(std::move(name)),
        options_(options) {}

  LogContents run() {
    if (size_ == 0) throw LogError(name_ + ": not an MCAP file: empty");
    if (size_ < mcap::kMagic.size() || std::memcmp(data_, mcap::kMagic.data(), mcap::kMagic.size()) != 0)
      throw LogError(name_ + ": not an MCAP file: no MCAP magic at byte 0");
    // A long log: its telemetry decoded ahead on several threads (the same result, sooner).
    unsigned threads =
        options_.threads > 0 ? options_.threads : std::min(4U, std::thread::hardware_concurrency());
    if (threads >= 2 && size_ / kMinMessageBytes >= options_.parallel_from_messages) {
      pre_ = predecode(data_, size_, threads);
      if (pre_->offsets.empty() && pre_->header_at == 0) pre_.reset();
    }
    // Capacity for the telemetry up front: one growth-and-copy of 100 MB less for an hour at
    // 100 Hz. A guess (no message is shorter than this); untouched capacity costs no memory pages.
    if (!pre_) core::reserve_huge(out_.telemetry, static_cast<std::size_t>(size_ / 400));
    std::uint64_t pos = mcap::kMagic.size();
    while (pos < size_) {
      if (footer_seen_) {
        const std::uint64_t rest = size_ - pos;
        if (rest == mcap::kMagic.size() && std::memcmp(data_ + pos, mcap::kMagic.data(), rest) == 0) {
          out_.complete = data_end_seen_;
        } else if (rest < mcap::kMagic.size() && std::memcmp(data_ + pos, mcap::kMagic.data(), rest) == 0) {
          warn("cut off inside the closing magic at byte " + std::to_string(pos) +
               "; every record is complete");
          out_.truncated_at = pos;
        } else {
          warn(std::to_string(rest) + " unexpected byte(s) after the footer at byte " + std::to_string(pos));
        }
        break;
      }
      Record r;
      Decoded d;
      const Parse p = parse(pos, r, d);
      if (p == Parse::kOk) {
        apply(r, d);
        pos = r.end;
        continue;
      }
      const std::optional<std::uint64_t> next = resync(pos + 1);
      if (next) {
        skip(pos, *next, "unreadable");
        pos = *next;
        continue;
      }
      if (p == Parse::kIncomplete) {
        out_.truncated_at = pos;
        warn("cut off: the record at byte " + std::to_string(pos) + " is incomplete (the file ends at byte " +
             std::to_string(size_) + "); every record before it was read");
      } else {
        skip(pos, size_, "unreadable to the end of the file");
      }
      break;
    }
    if (!footer_seen_ && !out_.truncated_at && pos >= size_) {
      out_.truncated_at = size_;
      warn("cut off at byte " + std::to_string(size_) +
           " after a complete record: no DataEnd/Footer (the log was not closed)");
    }
    if (footer_seen_ && !out_.complete && !out_.truncated_at && pos >= size_) {
      out_.truncated_at = size_;
      warn("cut off at byte " + std::to_string(size_) +
           ": the closing magic is missing; every record is complete");
    }
    if (data_end_seen_ && out_.skipped_bytes == 0) {
      out_.data_crc_ok = data_crc_ == 0 || data_crc_ == computed_crc_;
      if (!out_.data_crc_ok) warn("the data section's CRC does not match DataEnd's");
    }
    if (stats_messages_ && out_.skipped_bytes == 0 && *stats_messages_ != out_.messages)
      warn("Statistics says " + std::to_string(*stats_messages_) + " messages, " +
           std::to_string(out_.messages) + " were read");
    if (pre_) collect_telemetry();
    return std::move(out_);
  }

 private:
  void warn(const std::string& text) { out_.warnings.push_back(name_ + ": " + text); }

  /// With predecoded telemetry: the accepted samples in file order (usually all of them, moved).
  void collect_telemetry() {
    bool all_in_order = order_.size() == pre_->records.size();
    for (std::size_t i = 0; i < order_.size() && all_in_order; ++i)
      all_in_order = order_[i] == static_cast<std::int64_t>(i);
    if (all_in_order) {
      out_.telemetry = std::move(pre_->records);
      return;
    }
    out_.telemetry.reserve(order_.size());
    for (const std::int64_t k : order_) {
      out_.telemetry.push_back(k >= 0 ? std::move(pre_->records[static_cast<std::size_t>(k)])
                                      : std::move(inline_telemetry_[static_cast<std::size_t>(-k - 1)]));
    }
  }

  void skip(std::uint64_t from, std::uint64_t to, const char* what) {
    out_.skipped_bytes += to - from;
    ++out_.skipped_regions;
    warn("skipped " + std::to_string(to - from) + " " + what + " byte(s) at bytes " + std::to_string(from) +
         ".." + std::to_string(to - 1));
  }

  /// The first offset >= from where a plausible record starts (one the writer writes, complete,
  /// whose content parses) that is followed by the end of the file or another plausible prefix.
  std::optional<std::uint64_t> resync(std::uint64_t from) const {
    for (std::uint64_t q = from; q + mcap::kRecordPrefix <= size_; ++q) {
      if (!writer_opcode(data_[q])) continue;
      Record r;
      Decoded d;
      if (parse(q, r, d) != Parse::kOk) continue;
      if (r.end == size_) return q;
      if (r.end + 1 <= size_ && (writer_opcode(data_[r.end]) || data_[r.end] == mcap::kMagic[0])) return q;
    }
    return std::nullopt;
  }

  Parse parse(std::uint64_t pos, Record& r, Decoded& d) const {
    if (size_ - pos < mcap::kRecordPrefix) return Parse::kIncomplete;
    mcap::In prefix(data_ + pos, mcap::kRecordPrefix);
    r.opcode = prefix.u8();
    const std::uint64_t length = prefix.u64();
    if (!known_opcode(r.opcode)) return Parse::kInvalid;
    if (length > size_ - pos - mcap::kRecordPrefix) return Parse::kIncomplete;
    r.begin = pos;
    r.end = pos + mcap::kRecordPrefix + length;
    mcap::In in(data_ + pos + mcap::kRecordPrefix, static_cast<std::size_t>(length));
    switch (r.opcode) {
      case mcap::kHeader:
        d.header_profile = in.str();
        d.header_library = in.str();
        return in.at_end() ? Parse::kOk : Parse::kInvalid;
      case mcap::kSchema: {
        d.new_schema = in.u16();
        in.str();
        in.str();
        in.skip_block();
        return in.at_end() && d.new_schema != 0 ? Parse::kOk : Parse::kInvalid;
      }
      case mcap::kChannel: {
        d.new_channel = in.u16();
        const std::uint16_t schema = in.u16();
        in.str();
        in.str();
        in.skip_block();
        if (!in.at_end() || (schema != 0 && !schemas_.contains(schema))) return Parse::kInvalid;
        return Parse::kOk;
      }
      case mcap::kMessage: {
        d.channel = in.u16();
        in.u32();
        const std::uint64_t log_time = in.u64();
        in.u64();
        if (!in.ok() || !channels_.contains(d.channel)) return Parse::kInvalid;
        return decode_message(d, pos, log_time, in.rest_view()) ? Parse::kOk : Parse::kInvalid;
      }
      case mcap::kDataEnd:
        d.data_crc = in.u32();
        return in.at_end() ? Parse::kOk : Parse::kInvalid;
      case mcap::kStatistics: {
        d.stats_messages = in.u64();
        in.u16();
        for (int i = 0; i < 4; ++i) in.u32();  // channel, attachment, metadata, chunk counts
        in.u64();
        in.u64();
        in.skip_block();
        return in.at_end() ? Parse::kOk : Parse::kInvalid;
      }
      case mcap::kFooter:
        return length == 20 ? Parse::kOk : Parse::kInvalid;
      default:
        return Parse::kOk;  // a record this writer does not write (chunks, attachments, indexes): skipped
    }
  }

  bool decode_message(Decoded& d, std::uint64_t pos, std::uint64_t log_time, std::string_view payload) const {
    const Topic topic = channels_.topic(d.channel);
    if (topic == Topic::kTelemetry) {  // the hot path: parsed in place (Qt's parser when it cannot)
      if (pre_) {
        const std::size_t i = pre_->find(pos);
        if (i != kNone) {
          if (pre_->ok[i] == 0) return false;
          d.predecoded = i;
          return true;
        }
      }
      d.telemetry = decode_telemetry_payload(payload, log_time);
      return d.telemetry.has_value();
    }
    if (topic == Topic::kHeader) {  // its trajectory samples in place, the rest with Qt
      if (pre_ && pre_->header_at == pos) {
        d.predecoded_header = pre_->header.has_value();
        return d.predecoded_header;
      }
      d.header = decode_header_payload(payload);
      return d.header.has_value();
    }
    const std::optional<QJsonObject> parsed = json_object(payload);
    if (!parsed) return false;
    const QJsonObject& o = *parsed;
    switch (topic) {
      case Topic::kHeader:  // decoded above
      case Topic::kTelemetry:
        return false;
      case Topic::kRawFrames:
        d.raw = json::decode_raw_frame(o, log_time);
        return d.raw.has_value();
      case Topic::kEvents:
        d.event = json::decode_event(o, log_time);
        return d.event.has_value();
      case Topic::kLinkStats:
        d.stats = json::decode_link_stats(o, log_time);
        return d.stats.has_value();
      case Topic::kOther:
        break;
    }
    return true;  // another topic: valid JSON, kept out of the typed data
  }

  void apply(const Record& r, Decoded& d) {
    ++out_.records;
    switch (r.opcode) {
      case mcap::kHeader:
        out_.profile = d.header_profile;
        out_.library = d.header_library;
        break;
      case mcap::kSchema:
        schemas_.insert(d.new_schema);
        break;
      case mcap::kChannel: {
        mcap::In in(data_ + r.begin + mcap::kRecordPrefix, static_cast<std::size_t>(r.end - r.begin - 9));
        in.u16();
        in.u16();
        channels_.set(d.new_channel, in.str());
        break;
      }
      case mcap::kMessage:
        ++out_.messages;
        if (d.predecoded_header && !out_.header) out_.header = std::move(pre_->header);  // once: pos grows
        if (d.header && !out_.header) out_.header = std::move(d.header);
        if (d.predecoded != kNone) order_.push_back(static_cast<std::int64_t>(d.predecoded));
        if (d.telemetry && pre_) {
          inline_telemetry_.push_back(std::move(*d.telemetry));
          order_.push_back(-static_cast<std::int64_t>(inline_telemetry_.size()));
        } else if (d.telemetry) {
          out_.telemetry.push_back(std::move(*d.telemetry));
        }
        if (d.raw) out_.raw_frames.push_back(std::move(*d.raw));
        if (d.event) out_.events.push_back(std::move(*d.event));
        if (d.stats) out_.link_stats.push_back(std::move(*d.stats));
        break;
      case mcap::kDataEnd:
        data_end_seen_ = true;
        data_crc_ = d.data_crc.value_or(0);
        computed_crc_ = pre_ && pre_->data_end == r.begin && r.begin > 0
                            ? pre_->data_crc
                            : mcap::crc32_update(0, data_, static_cast<std::size_t>(r.begin));
        break;
      case mcap::kStatistics:
        stats_messages_ = d.stats_messages;
        break;
      case mcap::kFooter:
        footer_seen_ = true;
        break;
      default:
        break;
    }
  }

  /// The shortest telemetry message an hour-long log could have [bytes] (the threads' threshold).
  static constexpr std::uint64_t kMinMessageBytes = 400;

  const std::uint8_t* data_;
  std::uint64_t size_;
  std::string name_;
  ReadOptions options_;
  LogContents out_;
  std::optional<Predecoded> pre_;
  /// With pre_: the accepted telemetry in file order, k >= 0 pre_->records[k], k < 0
  /// inline_telemetry_[-k - 1] (decoded by this pass: not at a predecoded offset).
  std::vector<std::int64_t> order_;
  std::vector<TelemetryRecord> inline_telemetry_;
  /// Channel id -> its topic (known ones as an enum: the message loop does no string compares).
  struct Channels {
    std::map<std::uint16_t, Topic> topics;
    bool contains(std::uint16_t id) const { return topics.contains(id); }
    Topic topic(std::uint16_t id) const { return topics.at(id); }
    void set(std::uint16_t id, const std::string& name) {
      Topic t = Topic::kOther;
      if (name == kTopicHeader) t = Topic::kHeader;
      if (name == kTopicTelemetry) t = Topic::kTelemetry;
      if (name == kTopicRawFrames) t = Topic::kRawFrames;
      if (name == kTopicEvents) t = Topic::kEvents;
      if (name == kTopicLinkStats) t = Topic::kLinkStats;
      topics[id] = t;
    }
  } channels_;
  struct IdSet {
    std::vector<std::uint16_t> ids;
    bool contains(std::uint16_t id) const { return std::find(ids.begin(), ids.end(), id) != ids.end(); }
    void insert(std::uint16_t id) {
      if (!contains(id)) ids.push_back(id);
    }
  } schemas_;
  bool data_end_seen_ = false, footer_seen_ = false;
  std::uint32_t data_crc_ = 0, computed_crc_ = 0;
  std::optional<std::uint64_t> stats_messages_;
};

}  // namespace

LogContents read_log_bytes(const QByteArray& bytes, const std::string& name, const ReadOptions& options) {
  return Reader(bytes, name, options).run();
}

LogContents read_log(const QString& path, const ReadOptions& options) {
  const std::string name = path.toStdString();
  const QFileInfo info(path);
  if (!info.exists()) throw LogError(name + ": no such file");
  if (!info.isFile()) throw LogError(name + ": not a regular file");
  QFile file(path);
  if (!file.open(QIODevice::ReadOnly | QIODevice::Unbuffered))
    throw LogError(name + ": cannot read: " + file.errorString().toStdString());
  const qint64 size = file.size();
  // With huge pages: read whole into memory of our own backed by them. Every byte is visited two or
  // three times (the scan, the decoding threads, the reading pass): the page walks of a 4 KiB
  // file mapping cost more than the copy (an hour's 285 MB: 0.5 s of CPU to read instead of 0.67
  // s). And a log cut short while it is read reads as cut off. Without them: one mapping (copying
  // into 4 KiB pages would cost 1.8 s), parsed in place.
  if (size > 0 && core::huge_pages_available()) {
    QByteArray bytes(size, Qt::Uninitialized);
    core::advise_huge_pages(bytes.data(), static_cast<std::size_t>(size));
    qint64 got = 0;
    while (got < size) {
      const qint64 n = file.read(bytes.data() + got, size - got);
      if (n < 0) throw LogError(name + ": read failed: " + file.errorString().toStdString());
      if (n == 0) break;  // shorter than it was a moment ago: what there is, read as a cut-off log
      got += n;
    }
    if (got < size) bytes.truncate(got);
    return read_log_bytes(bytes, name, options);
  }
  if (size > 0) {
    if (uchar* mapped = file.map(0, size)) {
      LogContents contents =
          read_log_bytes(QByteArray::fromRawData(reinterpret_cast<const char*>(mapped), size), name, options);
      file.unmap(mapped);
      return contents;
    }
  }
  // A file without a size (a pipe, a special file system) or that cannot be mapped: read to its end.
  const QByteArray bytes = file.readAll();
  if (file.error() != QFileDevice::NoError)
    throw LogError(name + ": read failed: " + file.errorString().toStdString());
  return read_log_bytes(bytes, name, options);
}

}  // namespace ts::logs
