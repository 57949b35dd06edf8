#pragma once
// The station's session with one robot behind a bridge, on top of any Transport:
//
//   deframing (link::Deframer and its counters) -> dispatch by message type
//   handshake:   Hello (broadcast: the bridge answers and relays it), repeated every hello_retry_ms
//                until the robot's Hello arrives; handshake_failed() after handshake_timeout_ms.
//                The bridge's Hello is recorded (and timed). A robot Hello after the handshake
//                that answers one of our retries is not a restart; any other one is reported, and
//                so is a robot Heartbeat whose uptime went back (a restart whose boot Hello passed
//                for an answer). Frames of another protocol version are reported once as an event
//                and named in the handshake failure.
//   heartbeats:  to the robot at heartbeat_hz (default 5 Hz) while the link is up or lost-but-open;
//                last_seen_sequence = the last sequence received from the robot.
//   parameters:  set_parameters() sends SetParameters (repeated until Parameters arrives) and
//                compares the read-back field by field (floats bit-exact, as sent in binary32).
//   upload:      link::UploadSender (windowed chunks, acks, retransmissions), progress, and the
//                robot's hash compared with the station's.
//   run control: start_run() sends StartRun{hash, initial pose}, repeated until the robot shows it
//                is running (Status or telemetry flag); stop_run(), emergency_stop() (repeated
//                until the robot confirms).
//   telemetry:   TelemetryPose + TelemetryControl paired by t_ms into one TelemetrySample.
//   status:      the robot's state and faults (Status); the bridge's LinkStats.
//   statistics:  SessionStats below: received bytes/frames per second, CRC and framing errors,
//                sequence-gap loss, round-trip times; bridge and robot separately.
//   link health: "link lost" when no frame has come from the robot for link_lost_ms (1 s) or the
//                transport reports an error; when the transport reopens, the session says Hello
//                again and reports the robot's state truthfully once it knows it ("reconnected;
//                robot state running", "... aborted (faults: heartbeat timeout)", or "unknown").
//
// Time: all times come from Transport::now_ms() (the simulator's clock for simulated robots).
// The session ticks on its own QTimer (tick_interval_ms, 0 = none: the owner calls tick()) and on
// Transport::time_advanced().
//
// Thread: the Qt main thread; every member is called there and every signal is emitted there.
// The Session does not own the Transport; the Transport must outlive it.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include <QObject>
#include <QString>
#include <QTimer>

#include "trackstation/link/frame.hpp"
#include "trackstation/link/messages.hpp"
#include "trackstation/link/station/transport.hpp"
#include "trackstation/link/upload.hpp"

namespace ts::link::station {

struct SessionConfig {
  std::uint8_t robot_id = 0;                  ///< robot N at address 0x10 + N
  double heartbeat_hz = 5.0;                  ///< >= 2 Hz (the robot's failsafe is 0.5 s)
  std::uint32_t handshake_timeout_ms = 3000;  ///< from start() (or a reopen) to the robot's Hello
  std::uint32_t hello_retry_ms = 500;
  std::uint32_t link_lost_ms = 1000;     ///< no frame from the robot for this long: link lost
  std::uint32_t request_retry_ms = 300;  ///< SetParameters, StartRun, Stop, EmergencyStop resent
  std::uint32_t request_timeout_ms = 3000;
  std::uint32_t reconnect_state_wait_ms = 1000;  ///< after a reconnect: wait this long for the state
  std::uint32_t rate_window_ms = 1000;           ///< bytes/s and frames/s over this window
  int tick_interval_ms = 10;                     ///< internal tick timer (0: the owner calls tick())
  UploadConfig upload;
};

enum class LinkState : std::uint8_t {
  kClosed,       ///< not started, or stopped
  kHandshaking,  ///< transport open, waiting for the robot's Hello
  kUp,           ///< frames from the robot within link_lost_ms
  kLost,         ///< transport error, or silence for link_lost_ms
};
const char* to_string(LinkState state);
const char* to_string(RobotState state);
/// "heartbeat timeout, emergency stop" (empty for 0).
QString describe_faults(std::uint16_t faults);

/// Counters of the frames from one node (bridge or robot).
struct NodeStats {
  std::uint64_t frames = 0;         ///< good frames from this node
  std::uint64_t bytes = 0;          ///< their wire bytes (COBS-encoded, delimiter included)
  std::uint64_t sequence_gaps = 0;  ///< gaps in this node's sequence numbers
  std::uint64_t lost_frames = 0;    ///< frames missing in those gaps
  std::uint64_t duplicates = 0;
  std::uint64_t heartbeats = 0;
  double frames_per_s = 0;  ///< over the last rate window
  double bytes_per_s = 0;
  std::optional<std::uint64_t> last_frame_ms;  ///< transport time of the last frame
  /// [ms] request -> response round trip (Hello, SetParameters/GetParameters -> Parameters,
  /// UploadBegin -> UploadAck): last, min, mean over `rtt_samples`.
  std::optional<double> rtt_last_ms, rtt_min_ms;
  double rtt_sum_ms = 0;
  std::uint64_t rtt_samples = 0;
  /// [ms] heartbeat echo: the age of the station frame the node's heartbeat names as last seen.
  /// An upper bound of the round trip (includes up to one of the node's heartbeat periods).
  std::optional<double> echo_last_ms;
  std::optional<double> rtt_mean_ms() const;
  std::optional<Hello> hello;
};

struct SessionStats {
  LinkCounters rx;  ///< the deframer's counters (all sources together)
  std::uint64_t tx_bytes = 0, tx_frames = 0;
  double rx_bytes_per_s = 0, rx_frames_per_s = 0, tx_bytes_per_s = 0;
  NodeStats bridge, robot;
  std::uint64_t other_frames = 0;            ///< from neither the bridge nor our robot
  std::optional<LinkStats> bridge_reported;  ///< the bridge's own LinkStats (last received)
  std::uint64_t telemetry_samples = 0;       ///< paired samples emitted
  std::uint64_t telemetry_unpaired = 0;      ///< halves whose partner never came
  std::uint64_t undecodable = 0;             ///< good CRC, but the payload does not decode
  std::uint64_t link_losses = 0, reconnects = 0;
};

/// Where the station's idea of the robot state comes from.
enum class StateSource : std::uint8_t { kNone, kStatus, kTelemetry };

class Session : public QObject {
  Q_OBJECT
 public:
  explicit Session(Transport& transport, SessionConfig config = {}, QObject* parent = nullptr);
  ~Session() override;

  /// Opens the transport (if not open) and starts the handshake. false if it cannot open
  /// (the reason is transport().error_string()).
  bool start();
  /// Stops heartbeats and closes the transport.
  void stop_session();
  /// Timers, retries, heartbeats, link-lost detection, statistics. Called by the internal timer.
  void tick();

  /// Sends SetParameters; parameters_read_back() or parameters_failed() follows.
  void set_parameters(const ParameterValues& values);
  /// Sends GetParameters; parameters_read_back() (with sent = nullopt) follows.
  void request_parameters();
  /// Starts an upload (replaces one in progress); upload_finished() follows. false if `samples`
  /// is empty, too long or sample_time_ms is 0.
  bool upload(std::vector<TrajectorySampleWire> samples, std::uint16_t sample_time_ms);
  /// StartRun with the uploaded trajectory's hash and the initial pose; run_started() or
  /// start_failed() follows.
  void start_run(std::uint32_t trajectory_hash, float x_m, float y_m, float theta_rad);
  void stop_run();
  void emergency_stop();

  LinkState link_state() const { return link_state_; }
  const SessionStats& stats() const { return stats_; }
  std::optional<Status> robot_status() const { return status_; }
  /// The robot state the station believes, and where that belief comes from since the last
  /// (re)connect (kNone: nothing heard since).
  std::optional<RobotState> robot_state() const { return robot_state_; }
  StateSource robot_state_source() const { return state_source_; }
  std::uint8_t last_telemetry_flags() const { return last_flags_; }
  /// True while the robot is still coming to rest after a run stopped early (Stop, emergency stop,
  /// failsafe): it sends telemetry without the running flag until its wheels are at rest, and it
  /// refuses SetParameters and UploadBegin until then. Here: such a sample came less than three of
  /// its sample periods ago (transport time; the period from the samples' t_ms, at least 100 ms), and
  /// the ramp's last sample (flag at rest) has not come since: that one ends it at once.
  bool robot_stopping() const;
  Transport& transport() { return transport_; }
  const SessionConfig& config() const { return config_; }
  std::uint64_t now_ms() const { return transport_.now_ms(); }
  /// The uploader (while or after uploading), for its statistics.
  const UploadSender* uploader() const { return uploader_.get(); }

 signals:
  void link_state_changed(ts::link::station::LinkState state, const QString& reason);
  void handshake_done(const ts::link::Hello& robot);
  void handshake_failed(const QString& reason);
  /// sent: what set_parameters() sent (nullopt for request_parameters()). equal: read == *sent.
  /// differences: "gain_a sent 0.8 read 0.5; sample_time_ms sent 100 read 50" (empty if equal).
  void parameters_read_back(const ts::link::ParameterValues& read, bool equal, const QString& differences);
  void parameters_failed(const QString& reason);
  void upload_progress(int acknowledged, int total);
  /// ok: the robot holds the whole trajectory and its hash equals the station's.
  void upload_finished(bool ok, std::uint32_t station_hash, std::uint32_t robot_hash, const QString& reason);
  void run_started();
  void start_failed(const QString& reason);
  void status_received(const ts::link::Status& status);
  void telemetry(const ts::link::TelemetrySample& sample);
  void bridge_link_stats(const ts::link::LinkStats& stats);
  /// After a transport reopen: the robot answered Hello and its state is known (or the wait ran
  /// out): "reconnected; robot state running".
  void reconnected(const QString& description);
  /// Human-readable events for logs ("link lost: ...", "link restored", "robot said Hello again").
  void event(const QString& text);

 private:
  struct Request {
    MessageType type;
    QByteArray payload;  // re-encoded with a fresh sequence number on every send
    std::uint64_t first_sent_ms = 0, last_sent_ms = 0;
    int sends = 0;
  };

  template <typename Msg>
  void send(const Msg& msg, std::uint8_t destination);
  template <typename Msg>
  Request make_request(const Msg& msg);
  void send_payload(MessageType type, const QByteArray& payload, std::uint8_t destination);
  void resend(Request& request);
  void on_bytes(const QByteArray& bytes);
  void on_frame(const FrameView& frame);
  void on_robot_frame(const FrameView& frame);
  void on_transport_error(const QString& message);
  void on_transport_reopened();
  void set_link_state(LinkState state, const QString& reason);
  void begin_handshake();
  void send_hello();
  void send_heartbeat();
  void pump_upload();
  void finish_upload();
  void note_rtt(NodeStats& node, std::uint64_t sent_ms);
  /// "N frame(s) in protocol version V dropped: this station speaks version 1 (...)".
  QString version_mismatch() const;
  void update_rates();
  void set_robot_state(RobotState state, StateSource source);
  void maybe_report_recovery(bool timed_out);
  void on_telemetry_half(std::uint32_t t_ms, const TelemetryPose* pose, const TelemetryControl* control);
  NodeStats* node_of(std::uint8_t source);

  Transport& transport_;
  SessionConfig config_;
  std::uint8_t robot_address_;
  Deframer deframer_;
  SequenceTracker node_sequences_;
  LinkCounters bridge_seq_, robot_seq_;  // per-node sequence counters
  std::uint8_t tx_sequence_ = 0;
  std::array<std::uint64_t, 256> tx_time_ms_{};  // by sequence: when it was sent
  std::uint8_t last_rx_robot_sequence_ = 0;
  std::optional<std::uint8_t> last_echo_robot_, last_echo_bridge_;
  QTimer timer_;

  LinkState link_state_ = LinkState::kClosed;
  SessionStats stats_;
  bool started_ = false;
  bool handshaken_ = false;  // a robot Hello since the last (re)open
  // Hellos sent since the last begin_handshake() whose answers may still come: a robot Hello after
  // the handshake is a late answer to one of these (a retry crossed the first answer, or the
  // robot's boot Hello completed the handshake) while any is outstanding and the last was sent less
  // than handshake_timeout_ms ago; otherwise the robot said Hello by itself: it restarted.
  std::uint32_t hellos_unanswered_ = 0;
  // The uptime in the robot's last Heartbeat since start(): a smaller one means the robot restarted.
  std::optional<std::uint32_t> robot_uptime_ms_;
  std::uint64_t bad_version_told_ = 0;  // frames of another protocol version when that was first told
  bool after_reopen_ = false;
  std::uint64_t handshake_started_ms_ = 0, last_hello_ms_ = 0, last_heartbeat_ms_ = 0;
  std::uint64_t session_start_ms_ = 0;
  bool handshake_failed_reported_ = false;
  std::optional<std::uint64_t>
      recovered_ms_;       // link back (Hello after reopen, or frames again): waiting for state
  QString recovered_how_;  // "reconnected" or "link restored"
  bool feeding_ = false;   // inside deframer_.feed (re-entrant bytes are queued)
  QByteArray rx_backlog_;

  std::optional<ParameterValues> sent_parameters_;
  std::optional<Request> parameter_request_, start_request_, stop_request_, estop_request_;
  std::uint32_t start_hash_ = 0;

  std::vector<TrajectorySampleWire> upload_samples_;
  std::unique_ptr<UploadSender> uploader_;
  std::uint8_t upload_id_ = 0;
  std::uint16_t upload_reported_ = 0;
  bool upload_active_ = false;
  std::optional<std::uint64_t> upload_begin_sent_ms_;
  std::optional<UploadResult> upload_result_;

  std::optional<Status> status_;
  std::optional<RobotState> robot_state_;
  StateSource state_source_ = StateSource::kNone;
  std::uint8_t last_flags_ = 0;
  std::optional<std::uint64_t> last_stop_telemetry_ms_;  // transport time of the last stop-ramp half
  std::optional<std::uint32_t> last_telemetry_t_ms_;
  std::uint32_t telemetry_period_ms_ = 0;  // t_ms between the last two samples (0: not known yet)

  struct Halves {
    std::optional<TelemetryPose> pose;
    std::optional<TelemetryControl> control;
  };
  std::map<std::uint32_t, Halves> pending_telemetry_;

  // Rate window.
  std::uint64_t rate_window_start_ms_ = 0;
  std::uint64_t rate_rx_bytes_ = 0, rate_rx_frames_ = 0, rate_tx_bytes_ = 0;
  std::uint64_t rate_bridge_[2] = {0, 0}, rate_robot_[2] = {0, 0};  // frames, bytes at window start
};

}  // namespace ts::link::station
