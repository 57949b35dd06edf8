#pragma once
// Replay of a run log through the live decoder (docs/log-format.md, "Replay"):
//
//   log --read_log--> replay_frames() --ReplayTransport (a link::station::Transport, kind "replay")-->
//       bytes_received at each frame's recorded time --> link::station::Session (Deframer, decoders,
//       telemetry pairing, counters) --> ReplayPlayer's signals (telemetry, events, time)
//
// Frames: a log with received raw frames (run --log) is fed its "rx" frames as recorded. A log
// without any (simulate --log) is fed its telemetry channel encoded as the robot would have sent it
// (TelemetryPose + TelemetryControl per sample, from robot 0): the same path, at wire resolution.
//
// The Session is started as live (Hellos, heartbeats): what it writes is accepted and dropped
// (counted). Nobody answers, so telemetry does not wait for a handshake (the Session decodes
// telemetry in any link state) and the replay's Session never reports a handshake failure; when the
// robot's Hello is in the recorded frames the link goes "up" as it did live.
//
// Time: the replay clock is the log's log_time [ns], which the transport's now_ms() reports, so the
// Session's timeouts and rates run on recorded time. It moves only through advance(wall_ms),
// seek(), step() (or the player's own timer, when configured): tests drive it explicitly.
//
// Thread: the Qt main thread (the Session's); every signal is emitted there, synchronously.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <QByteArray>
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QTimer>

#include "trackstation/link/messages.hpp"
#include "trackstation/link/station/session.hpp"
#include "trackstation/link/station/transport.hpp"
#include "trackstation/logs/log_reader.hpp"
#include "trackstation/logs/log_records.hpp"

namespace ts::logs {

/// One chunk of received bytes at its recorded time.
struct ReplayFrame {
  std::uint64_t time_ns = 0;  ///< [ns] log_time
  QByteArray bytes;           ///< wire bytes (COBS, delimiter included)
};

/// Where the replayed frames come from.
enum class FrameSource : std::uint8_t {
  kRecorded,     ///< the log's /trackstation/link/raw "rx" frames
  kSynthesized,  ///< encoded from /trackstation/telemetry (a log without raw frames)
};
const char* to_string(FrameSource source);

struct ReplayFrames {
  std::vector<ReplayFrame> frames;  ///< in log order (recorded) or by telemetry log_time
  FrameSource source = FrameSource::kRecorded;
  std::uint8_t robot_id = 0;  ///< the robot whose frames the Session decodes (first robot source seen)
  /// The station id of the run (from the robot's first Hello answer that names one; 0 if none): the
  /// replay's Session takes it, so that the recorded answer gives it the run's session address.
  std::uint32_t station_id = 0;
};
/// The frames to replay for `contents` (see the header comment). Synthesized telemetry: t_ms =
/// round(t * 1000), flags = the record's flags, else running | wheel saturated (simulate's
/// `saturated`); a sample without t is skipped.
ReplayFrames replay_frames(const LogContents& contents);

/// The telemetry record of a decoded link sample, as SessionLogger logs it: the reference from the
/// header's trajectory sample k = t / sample_time_ms when there is one (else the sample's wire
/// reference), the pose, command, errors and measured wheel speeds at wire resolution, the flags.
TelemetryRecord telemetry_record_from_link(const link::TelemetrySample& sample, const LogHeader* header,
                                           std::uint16_t sample_time_ms, std::uint64_t log_time_ns);

/// The link::station::Transport of a replay: delivers the frames at their times on its own clock.
/// Between frames the clock moves in tick_ms steps, each followed by time_advanced() (so the
/// Session ticks as it does live, on a 10 ms grid); it never goes back. write() is accepted and
/// dropped while open (counted). Thread: the Qt main thread.
class ReplayTransport final : public link::station::Transport {
  Q_OBJECT
 public:
  ReplayTransport(std::vector<ReplayFrame> frames, QString source_name, std::uint32_t tick_ms = 10,
                  QObject* parent = nullptr);
  ~ReplayTransport() override;

  bool open() override;
  void close() override;
  bool is_open() const override { return open_; }
  bool write(const QByteArray& bytes) override;
  link::station::TransportDescription description() const override;
  QString error_string() const override { return {}; }
  std::uint64_t now_ms() const override { return clock_ns_ / 1'000'000u; }
  std::uint64_t now_ns() const { return clock_ns_; }

  /// Moves the clock to t_ns (ticking on the way), delivering every frame with time_ns <= t_ns at
  /// its time. Nothing happens while closed.
  void advance_to(std::uint64_t t_ns);
  /// Moves the clock to the next frame's time and delivers it. false at the end (or closed).
  bool deliver_next();
  std::optional<std::uint64_t> next_frame_ns() const;
  std::size_t frames_delivered() const { return next_; }
  std::size_t frame_count() const { return frames_.size(); }
  std::uint64_t writes_dropped() const { return writes_dropped_; }
  std::uint64_t bytes_dropped() const { return bytes_dropped_; }

 private:
  void move_clock_to(std::uint64_t t_ns);

  std::vector<ReplayFrame> frames_;
  QString source_name_;
  std::uint64_t tick_ns_;
  std::size_t next_ = 0;
  std::uint64_t clock_ns_ = 0, next_tick_ns_ = 0;
  bool open_ = false;
  std::uint64_t writes_dropped_ = 0, bytes_dropped_ = 0;
};

struct ReplayPlayerConfig {
  bool use_timer = true;                       ///< false: time moves only through advance() (tests, headless)
  int timer_interval_ms = 20;                  ///< [ms] wall clock between timer turns (GUI)
  std::size_t fast_frames_per_advance = 5000;  ///< fast mode: frames per advance() (one event-loop turn)
  std::uint32_t tick_ms = 10;                  ///< [ms] the Session's tick grid on replay time
};

/// A log played back: open, play/pause, speed 0.1x..10x, seek, step, and an as-fast-as-possible mode.
/// Owns the ReplayTransport and the Session; a backward seek (or reopen) replaces both.
/// Thread: the Qt main thread.
class ReplayPlayer : public QObject {
  Q_OBJECT
 public:
  static constexpr double kMinSpeed = 0.1, kMaxSpeed = 10.0;

  explicit ReplayPlayer(ReplayPlayerConfig config = {}, QObject* parent = nullptr);
  ~ReplayPlayer() override;

  /// Reads the log and rewinds to 0 (paused; reset() is emitted if a log was open). A damaged or cut
  /// log is read as far as it is readable (warnings() names the offsets). Throws LogError for a
  /// missing, unreadable or non-MCAP file, or a log with neither telemetry nor received frames.
  void open(const QString& path);
  /// The same over contents already read (`name` in messages).
  void open_contents(LogContents contents, const QString& name);
  bool is_open() const { return transport_ != nullptr; }

  const LogContents& contents() const { return contents_; }
  const LogHeader* header() const { return contents_.header ? &*contents_.header : nullptr; }
  const std::vector<std::string>& warnings() const { return contents_.warnings; }
  FrameSource frame_source() const { return frames_.source; }
  std::size_t frame_count() const { return frames_.frames.size(); }
  /// [s] the last record's log time (telemetry, frame or event).
  double duration_s() const { return static_cast<double>(duration_ns_) * 1e-9; }
  /// [s] the replay clock.
  double position_s() const { return static_cast<double>(position_ns_) * 1e-9; }
  /// The log's events (timeline markers), in log order.
  const std::vector<EventRecord>& events() const { return contents_.events; }

  void play();
  void pause();
  bool playing() const { return playing_; }
  /// false (and no change) outside [kMinSpeed, kMaxSpeed] or not finite.
  bool set_speed(double speed);
  double speed() const { return speed_; }
  /// As fast as possible: advance() delivers fast_frames_per_advance frames whatever the wall time.
  void set_fast(bool fast) { fast_ = fast; }
  bool fast() const { return fast_; }

  /// Moves the replay clock to t_s (clamped to [0, duration]), decoding as fast as possible on the
  /// way; backwards: reset(), then again from the start. Keeps playing/paused as it was.
  void seek(double t_s);
  /// To the next decoded telemetry sample, then paused. false when there is none (at the end).
  bool step();
  /// One turn of play: while playing, wall_ms of wall clock times the speed (or a batch of frames in
  /// fast mode). The player's timer calls it; tests call it directly.
  void advance(std::uint64_t wall_ms);
  /// Decodes everything left as fast as possible (headless); finished() follows.
  void run_to_end();

  /// The replay's Session (replaced by a backward seek; null before open()).
  const link::station::Session* session() const { return session_.get(); }
  std::uint64_t telemetry_samples() const { return samples_; }  ///< decoded since the last reset
  std::size_t frames_delivered() const { return transport_ ? transport_->frames_delivered() : 0; }
  std::uint64_t writes_dropped() const;

 signals:
  /// Consumers clear what they accumulated: the replay starts again from 0 (backward seek, reopen).
  void reset();
  void time_changed(double t_s);
  /// A sample decoded by the Session from the replayed frames, and its record (as SessionLogger
  /// would log it, log_time = the replay clock).
  void telemetry(const ts::link::TelemetrySample& sample, const ts::logs::TelemetryRecord& record);
  void event_reached(const ts::logs::EventRecord& event);
  void playing_changed(bool playing);
  /// The clock reached the end of the log (once per pass).
  void finished();

 private:
  void rebuild();
  /// Delivers up to t_ns (events on the way); stops early after a sample when stop_after_sample.
  void run_until(std::uint64_t t_ns, bool stop_after_sample = false);
  void emit_events_until(std::uint64_t t_ns);
  void check_end();
  void on_timer();

  ReplayPlayerConfig config_;
  QString name_;
  LogContents contents_;
  ReplayFrames frames_;
  std::unique_ptr<ReplayTransport> transport_;
  std::unique_ptr<link::station::Session> session_;
  std::uint64_t duration_ns_ = 0, position_ns_ = 0;
  std::size_t next_event_ = 0;
  std::uint64_t samples_ = 0;
  double speed_ = 1.0;
  double carry_ns_ = 0;  // sub-ns remainder of speed * wall time
  bool playing_ = false, fast_ = false, finished_emitted_ = false;
  QTimer timer_;
  QElapsedTimer wall_;
};

}  // namespace ts::logs
