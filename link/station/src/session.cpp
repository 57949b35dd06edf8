#include "trackstation/link/station/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include <QStringList>

namespace ts::link::station {
namespace {

QString hex32(std::uint32_t v) {
  return QStringLiteral("0x%1").arg(v, 8, 16, QLatin1Char('0'));
}

/// Wire bytes of a delivered frame: COBS adds one code byte per started 254 bytes, plus the delimiter.
std::uint64_t wire_size(const FrameView& f) {
  const std::size_t raw = kHeaderSize + f.payload.size() + kCrcSize;
  return cobs_max_encoded_size(raw) + 1;
}

QString describe_parameter_differences(const ParameterValues& sent, const ParameterValues& read) {
  QStringList diffs;
  auto num = [](double v) { return QString::number(v, 'g', 9); };
  if (sent.gain_mode != read.gain_mode)
    diffs << QStringLiteral("gain_mode sent %1 read %2")
                 .arg(static_cast<int>(sent.gain_mode))
                 .arg(static_cast<int>(read.gain_mode));
  auto fcmp = [&](const char* name, float a, float b) {
    if (std::memcmp(&a, &b, sizeof a) != 0)
      diffs << QStringLiteral("%1 sent %2 read %3").arg(QLatin1String(name), num(a), num(b));
  };
  fcmp("gain_a", sent.gain_a, read.gain_a);
  fcmp("gain_b", sent.gain_b, read.gain_b);
  fcmp("gain_c", sent.gain_c, read.gain_c);
  auto icmp = [&](const char* name, unsigned a, unsigned b) {
    if (a != b) diffs << QStringLiteral("%1 sent %2 read %3").arg(QLatin1String(name)).arg(a).arg(b);
  };
  icmp("sample_time_ms", sent.sample_time_ms, read.sample_time_ms);
  icmp("max_wheel_speed_mmps", sent.max_wheel_speed_mmps, read.max_wheel_speed_mmps);
  icmp("max_wheel_accel_mmps2", sent.max_wheel_accel_mmps2, read.max_wheel_accel_mmps2);
  icmp("controller", static_cast<unsigned>(sent.controller), static_cast<unsigned>(read.controller));
  return diffs.join(QStringLiteral("; "));
}

std::optional<RobotState> state_from_flags(std::uint8_t flags) {
  if (flags & telemetry_flag::kFinished) return RobotState::kFinished;
  if (flags & (telemetry_flag::kEmergencyStop | telemetry_flag::kFailsafe)) return RobotState::kAborted;
  if (flags & telemetry_flag::kRunning) return RobotState::kRunning;
  return std::nullopt;
}

}  // namespace

const char* to_string(LinkState state) {
  switch (state) {
    case LinkState::kClosed:
      return "closed";
    case LinkState::kHandshaking:
      return "handshaking";
    case LinkState::kUp:
      return "up";
    case LinkState::kLost:
      return "lost";
  }
  return "?";
}

const char* to_string(RobotState state) {
  switch (state) {
    case RobotState::kIdle:
      return "idle";
    case RobotState::kLoaded:
      return "loaded";
    case RobotState::kRunning:
      return "running";
    case RobotState::kFinished:
      return "finished";
    case RobotState::kAborted:
      return "aborted";
    case RobotState::kFault:
      return "fault";
  }
  return "?";
}

QString describe_faults(std::uint16_t faults) {
  static constexpr struct {
    std::uint16_t bit;
    const char* name;
  } kNames[] = {{fault::kHeartbeatTimeout, "heartbeat timeout"},
                {fault::kEmergencyStop, "emergency stop"},
                {fault::kMotorDriver, "motor driver"},
                {fault::kEncoder, "encoder"},
                {fault::kInvalidParameters, "invalid parameters"},
                {fault::kTrajectoryHash, "trajectory hash mismatch"}};
  QStringList names;
  std::uint16_t rest = faults;
  for (const auto& n : kNames) {
    if (faults & n.bit) names << QLatin1String(n.name);
    rest = static_cast<std::uint16_t>(rest & ~n.bit);
  }
  if (rest != 0) names << QStringLiteral("unknown 0x%1").arg(rest, 4, 16, QLatin1Char('0'));
  return names.join(QStringLiteral(", "));
}

std::optional<double> NodeStats::rtt_mean_ms() const {
  if (rtt_samples == 0) return std::nullopt;
  return rtt_sum_ms / static_cast<double>(rtt_samples);
}

Session::Session(Transport& transport, SessionConfig config, QObject* parent)
    : QObject(parent),
      transport_(transport),
      config_(std::move(config)),
      robot_address_(address::robot(config_.robot_id)) {
  QObject::connect(&transport_, &Transport::bytes_received, this, &Session::on_bytes);
  QObject::connect(&transport_, &Transport::error_occurred, this, &Session::on_transport_error);
  QObject::connect(&transport_, &Transport::reopened, this, &Session::on_transport_reopened);
  QObject::connect(&transport_, &Transport::time_advanced, this, &Session::tick);
  if (config_.tick_interval_ms > 0) {
    timer_.setInterval(config_.tick_interval_ms);
    timer_.callOnTimeout(this, &Session::tick);
  }
}

Session::~Session() = default;

bool Session::start() {
  if (!transport_.is_open() && !transport_.open()) return false;
  started_ = true;
  robot_uptime_ms_.reset();
  session_start_ms_ = now_ms();
  rate_window_start_ms_ = session_start_ms_;
  if (config_.tick_interval_ms > 0) timer_.start();
  begin_handshake();
  return true;
}

void Session::stop_session() {
  started_ = false;
  timer_.stop();
  transport_.close();
  set_link_state(LinkState::kClosed, QStringLiteral("session stopped"));
}

void Session::begin_handshake() {
  handshaken_ = false;
  hellos_unanswered_ = 0;
  handshake_failed_reported_ = false;
  handshake_started_ms_ = now_ms();
  set_link_state(LinkState::kHandshaking, QStringLiteral("saying Hello to robot %1").arg(config_.robot_id));
  send_hello();
}

void Session::send_hello() {
  Hello hello;
  hello.protocol_version = kProtocolVersion;
  hello.capabilities = capability::kTelemetry | capability::kTrajectoryUpload | capability::kScheduledGains;
  hello.robot_id = 0;
  last_hello_ms_ = now_ms();
  ++hellos_unanswered_;
  // Broadcast: the bridge answers it and relays it, the robot answers it; one sequence number, so
  // neither sees a gap for a frame meant for the other.
  send(hello, address::kBroadcast);
}

void Session::send_heartbeat() {
  Heartbeat hb;
  hb.uptime_ms = static_cast<std::uint32_t>(now_ms() - session_start_ms_);
  hb.last_seen_sequence = last_rx_robot_sequence_;
  last_heartbeat_ms_ = now_ms();
  send(hb, robot_address_);
}

template <typename Msg>
void Session::send(const Msg& msg, std::uint8_t destination) {
  std::array<std::uint8_t, kMaxPayloadSize> payload{};
  const auto n = msg.encode(payload);
  if (!n) return;
  send_payload(Msg::kType,
               QByteArray(reinterpret_cast<const char*>(payload.data()), static_cast<qsizetype>(*n)),
               destination);
}

template <typename Msg>
Session::Request Session::make_request(const Msg& msg) {
  std::array<std::uint8_t, kMaxPayloadSize> payload{};
  const auto n = msg.encode(payload);
  Request r{Msg::kType,
            QByteArray(reinterpret_cast<const char*>(payload.data()), static_cast<qsizetype>(n.value_or(0)))};
  return r;
}

void Session::send_payload(MessageType type, const QByteArray& payload, std::uint8_t destination) {
  std::array<std::uint8_t, kMaxWireFrameSize> out{};
  const Header header{kProtocolVersion, type, address::kStation, destination, tx_sequence_};
  const auto n =
      encode_frame(header,
                   std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(payload.constData()),
                                                 static_cast<std::size_t>(payload.size())),
                   out);
  if (!n) return;
  tx_time_ms_[tx_sequence_] = now_ms();
  ++tx_sequence_;
  if (!transport_.is_open()) return;  // the sequence number is spent: the peer sees the gap as loss
  if (transport_.write(QByteArray(reinterpret_cast<const char*>(out.data()), static_cast<qsizetype>(*n)))) {
    stats_.tx_bytes += *n;
    ++stats_.tx_frames;
  }
}

void Session::resend(Request& request) {
  const std::uint64_t now = now_ms();
  if (request.sends == 0) request.first_sent_ms = now;
  request.last_sent_ms = now;
  ++request.sends;
  send_payload(request.type, request.payload, robot_address_);
}

// ---------------------------------------------------------------------------------------------
// Commands.

void Session::set_parameters(const ParameterValues& values) {
  sent_parameters_ = values;
  parameter_request_ = make_request(SetParameters{values});
  resend(*parameter_request_);
}

void Session::request_parameters() {
  sent_parameters_.reset();
  parameter_request_ = make_request(GetParameters{});
  resend(*parameter_request_);
}

bool Session::upload(std::vector<TrajectorySampleWire> samples, std::uint16_t sample_time_ms) {
  if (samples.empty() || samples.size() > kMaxTrajectorySamples || sample_time_ms == 0) return false;
  upload_samples_ = std::move(samples);
  ++upload_id_;
  uploader_ = std::make_unique<UploadSender>(std::span<const TrajectorySampleWire>(upload_samples_),
                                             sample_time_ms, upload_id_, config_.upload);
  upload_active_ = true;
  upload_reported_ = 0;
  upload_begin_sent_ms_.reset();
  upload_result_.reset();
  pump_upload();
  return true;
}

void Session::start_run(std::uint32_t trajectory_hash, float x_m, float y_m, float theta_rad) {
  start_hash_ = trajectory_hash;
  pending_telemetry_.clear();
  StartRun start;
  start.trajectory_hash = trajectory_hash;
  start.initial_x_m = x_m;
  start.initial_y_m = y_m;
  start.initial_theta_rad = theta_rad;
  start_request_ = make_request(start);
  resend(*start_request_);
}

void Session::stop_run() {
  start_request_.reset();
  stop_request_ = make_request(Stop{});
  resend(*stop_request_);
}

void Session::emergency_stop() {
  start_request_.reset();
  estop_request_ = make_request(EmergencyStop{});
  resend(*estop_request_);
}

// ---------------------------------------------------------------------------------------------
// Receiving.

void Session::on_bytes(const QByteArray& bytes) {
  if (feeding_) {  // a handler wrote and the transport answered synchronously
    rx_backlog_ += bytes;
    return;
  }
  feeding_ = true;
  QByteArray chunk = bytes;
  while (!chunk.isEmpty()) {
    deframer_.feed(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(chunk.constData()),
                                                 static_cast<std::size_t>(chunk.size())),
                   [this](const FrameView& frame) { on_frame(frame); });
    chunk = std::exchange(rx_backlog_, QByteArray());
  }
  feeding_ = false;
  stats_.rx = deframer_.counters();
  if (stats_.rx.bad_version > 0 && bad_version_told_ == 0) {
    bad_version_told_ = stats_.rx.bad_version;
    emit event(version_mismatch());
  }
}

QString Session::version_mismatch() const {
  return QStringLiteral(
             "%1 frame(s) in protocol version %2 dropped: this station speaks version %3 (the firmware "
             "and the station are from different releases)")
      .arg(deframer_.counters().bad_version)
      .arg(deframer_.last_bad_version())
      .arg(kProtocolVersion);
}

NodeStats* Session::node_of(std::uint8_t source) {
  if (source == address::kBridge) return &stats_.bridge;
  if (source == robot_address_) return &stats_.robot;
  return nullptr;
}

void Session::note_rtt(NodeStats& node, std::uint64_t sent_ms) {
  const std::uint64_t now = now_ms();
  if (sent_ms > now) return;
  const double rtt = static_cast<double>(now - sent_ms);
  node.rtt_last_ms = rtt;
  node.rtt_min_ms = node.rtt_min_ms ? std::min(*node.rtt_min_ms, rtt) : rtt;
  node.rtt_sum_ms += rtt;
  ++node.rtt_samples;
}

void Session::on_frame(const FrameView& frame) {
  stats_.rx = deframer_.counters();
  const std::uint8_t source = frame.header.source;
  NodeStats* node = node_of(source);
  if (node == nullptr) {
    ++stats_.other_frames;
    return;
  }
  LinkCounters& seq = source == address::kBridge ? bridge_seq_ : robot_seq_;
  if (frame.header.type == MessageType::kHello) node_sequences_.reset(source);  // it (re)started
  node_sequences_.observe(source, frame.header.sequence, seq);
  node->sequence_gaps = seq.sequence_gaps;
  node->lost_frames = seq.lost_frames;
  node->duplicates = seq.duplicates;
  ++node->frames;
  node->bytes += wire_size(frame);
  node->last_frame_ms = now_ms();

  if (source == address::kBridge) {
    switch (frame.header.type) {
      case MessageType::kHello:
        if (auto h = decode_message<Hello>(frame)) {
          if (!node->hello || now_ms() - last_hello_ms_ < config_.hello_retry_ms)
            note_rtt(*node, last_hello_ms_);
          node->hello = *h;
          emit event(QStringLiteral("bridge said Hello (firmware %1.%2.%3)")
                         .arg(h->firmware_major)
                         .arg(h->firmware_minor)
                         .arg(h->firmware_patch));
        } else {
          ++stats_.undecodable;
        }
        return;
      case MessageType::kHeartbeat:
        if (auto hb = decode_message<Heartbeat>(frame)) {
          ++node->heartbeats;
          if (last_echo_bridge_ != hb->last_seen_sequence) {
            last_echo_bridge_ = hb->last_seen_sequence;
            const std::uint64_t sent = tx_time_ms_[hb->last_seen_sequence];
            if (sent <= now_ms()) node->echo_last_ms = static_cast<double>(now_ms() - sent);
          }
        } else {
          ++stats_.undecodable;
        }
        return;
      case MessageType::kLinkStats:
        if (auto ls = decode_message<LinkStats>(frame)) {
          stats_.bridge_reported = *ls;
          emit bridge_link_stats(*ls);
        } else {
          ++stats_.undecodable;
        }
        return;
      default:
        return;  // nothing else is expected from the bridge
    }
  }
  on_robot_frame(frame);
}

void Session::on_robot_frame(const FrameView& frame) {
  NodeStats& node = stats_.robot;
  last_rx_robot_sequence_ = frame.header.sequence;
  const std::uint64_t now = now_ms();
  if (link_state_ == LinkState::kLost && handshaken_) {
    set_link_state(LinkState::kUp, QStringLiteral("frames from the robot again"));
    recovered_ms_ = now;
    recovered_how_ = QStringLiteral("link restored");
    state_source_ = StateSource::kNone;
  }

  switch (frame.header.type) {
    case MessageType::kHello: {
      const auto h = decode_message<Hello>(frame);
      if (!h) break;
      node.hello = *h;
      if (handshaken_) {
        // The first Hello may have been the robot's own boot Hello, so every Hello we sent may still
        // be answered: those answers are the same robot, the same stream, no restart.
        const bool answer = hellos_unanswered_ > 0 && now - last_hello_ms_ < config_.handshake_timeout_ms;
        hellos_unanswered_ = answer ? hellos_unanswered_ - 1 : 0;
        if (answer) return;
      }
      deframer_.sequences().reset(frame.header.source);
      if (handshaken_) {
        emit event(QStringLiteral("robot %1 said Hello again (it restarted?)").arg(h->robot_id));
        robot_uptime_ms_.reset();  // told once: its next Heartbeat sets a new reference
        state_source_ = StateSource::kNone;
        return;
      }
      note_rtt(node, last_hello_ms_);
      handshaken_ = true;
      const bool after_reopen = after_reopen_;
      after_reopen_ = false;
      set_link_state(LinkState::kUp, QStringLiteral("robot %1 said Hello (protocol %2, firmware %3.%4.%5)")
                                         .arg(h->robot_id)
                                         .arg(h->protocol_version)
                                         .arg(h->firmware_major)
                                         .arg(h->firmware_minor)
                                         .arg(h->firmware_patch));
      if (after_reopen) {
        recovered_ms_ = now;
        recovered_how_ = QStringLiteral("reconnected");
        state_source_ = StateSource::kNone;
      }
      send_heartbeat();
      emit handshake_done(*h);
      return;
    }
    case MessageType::kHeartbeat: {
      const auto hb = decode_message<Heartbeat>(frame);
      if (!hb) break;
      ++node.heartbeats;
      // The robot's uptime restarts at its boot: one that went back (not by the 49.7-day wrap) means a
      // restart, also one whose boot Hello was taken for the answer to one of our Hellos.
      if (robot_uptime_ms_ && hb->uptime_ms < *robot_uptime_ms_ &&
          *robot_uptime_ms_ - hb->uptime_ms < (1u << 31)) {
        emit event(QStringLiteral("robot %1 restarted (its uptime went back from %2 s to %3 s)")
                       .arg(config_.robot_id)
                       .arg(*robot_uptime_ms_ / 1000.0, 0, 'f', 1)
                       .arg(hb->uptime_ms / 1000.0, 0, 'f', 1));
        deframer_.sequences().reset(frame.header.source);
        state_source_ = StateSource::kNone;
      }
      robot_uptime_ms_ = hb->uptime_ms;
      if (last_echo_robot_ != hb->last_seen_sequence) {
        last_echo_robot_ = hb->last_seen_sequence;
        const std::uint64_t sent = tx_time_ms_[hb->last_seen_sequence];
        if (sent <= now) node.echo_last_ms = static_cast<double>(now - sent);
      }
      return;
    }
    case MessageType::kParameters: {
      const auto p = decode_message<Parameters>(frame);
      if (!p) break;
      if (parameter_request_) {
        note_rtt(node, parameter_request_->last_sent_ms);
        parameter_request_.reset();
      }
      const bool equal = !sent_parameters_ || *sent_parameters_ == p->values;
      const QString diffs = sent_parameters_ && !equal
                                ? describe_parameter_differences(*sent_parameters_, p->values)
                                : QString();
      emit parameters_read_back(p->values, equal, diffs);
      return;
    }
    case MessageType::kStatus: {
      const auto s = decode_message<Status>(frame);
      if (!s) break;
      status_ = *s;
      set_robot_state(s->state, StateSource::kStatus);
      maybe_report_recovery(false);  // "reconnected; robot state ..." before anyone acts on the Status
      emit status_received(*s);
      if (start_request_) {
        if (s->state == RobotState::kRunning) {
          start_request_.reset();
          emit run_started();
        } else if (s->state == RobotState::kAborted || s->state == RobotState::kFault || s->faults != 0) {
          // (A Status "loaded" without faults may have been sent before the robot saw StartRun.)
          start_request_.reset();
          QString why =
              QStringLiteral("robot refused the start: state %1").arg(QLatin1String(to_string(s->state)));
          if (s->faults) why += QStringLiteral(" (faults: %1)").arg(describe_faults(s->faults));
          emit start_failed(why);
        }
      }
      if (stop_request_ && s->state != RobotState::kRunning) stop_request_.reset();
      if (estop_request_ && (s->state == RobotState::kAborted || (s->faults & fault::kEmergencyStop)))
        estop_request_.reset();
      return;
    }
    case MessageType::kTelemetryPose: {
      const auto p = decode_message<TelemetryPose>(frame);
      if (!p) break;
      on_telemetry_half(p->t_ms, &*p, nullptr);
      return;
    }
    case MessageType::kTelemetryControl: {
      const auto c = decode_message<TelemetryControl>(frame);
      if (!c) break;
      on_telemetry_half(c->t_ms, nullptr, &*c);
      return;
    }
    case MessageType::kUploadAck: {
      const auto a = decode_message<UploadAck>(frame);
      if (!a) break;
      if (uploader_ && upload_active_) {
        if (upload_begin_sent_ms_) {
          note_rtt(node, *upload_begin_sent_ms_);
          upload_begin_sent_ms_.reset();
        }
        uploader_->on_ack(*a, static_cast<std::uint32_t>(now));
        pump_upload();
      }
      return;
    }
    case MessageType::kUploadResult: {
      const auto r = decode_message<UploadResult>(frame);
      if (!r) break;
      if (uploader_ && upload_active_) {
        upload_result_ = *r;
        uploader_->on_result(*r, static_cast<std::uint32_t>(now));
        pump_upload();
      }
      return;
    }
    default:
      return;  // unknown or not for the station: ignored
  }
  ++stats_.undecodable;
}

void Session::on_telemetry_half(std::uint32_t t_ms, const TelemetryPose* pose,
                                const TelemetryControl* control) {
  const std::uint8_t flags = pose ? pose->flags : control->flags;
  last_flags_ = flags;
  if (last_telemetry_t_ms_ && t_ms > *last_telemetry_t_ms_)
    telemetry_period_ms_ = t_ms - *last_telemetry_t_ms_;
  last_telemetry_t_ms_ = t_ms;
  if (flags & (telemetry_flag::kRunning | telemetry_flag::kAtRest))
    last_stop_telemetry_ms_.reset();  // running, or the ramp's last sample: the wheels are at rest
  else
    last_stop_telemetry_ms_ = now_ms();  // the ramp to rest after a stop (firmware: robot_app.cpp)
  if (start_request_ && (flags & telemetry_flag::kRunning)) {
    start_request_.reset();
    emit run_started();
  }
  if (const auto s = state_from_flags(flags)) set_robot_state(*s, StateSource::kTelemetry);
  maybe_report_recovery(false);

  // Halves whose partner has not come within 2 s of newer samples (or a restart of t) are lost.
  constexpr std::uint32_t kPairWindowMs = 2000;
  for (auto it = pending_telemetry_.begin(); it != pending_telemetry_.end();) {
    if (it->first + kPairWindowMs < t_ms || it->first > t_ms + kPairWindowMs ||
        pending_telemetry_.size() > 64) {
      ++stats_.telemetry_unpaired;
      it = pending_telemetry_.erase(it);
    } else {
      ++it;
    }
  }
  Halves& h = pending_telemetry_[t_ms];
  if (pose) h.pose = *pose;
  if (control) h.control = *control;
  if (h.pose && h.control) {
    const TelemetrySample sample = telemetry_sample(*h.pose, *h.control);
    pending_telemetry_.erase(t_ms);
    ++stats_.telemetry_samples;
    emit telemetry(sample);
  }
}

bool Session::robot_stopping() const {
  if (!last_stop_telemetry_ms_) return false;
  const std::uint64_t quiet_ms = 3 * std::max<std::uint64_t>(telemetry_period_ms_, 100);
  return now_ms() - *last_stop_telemetry_ms_ < quiet_ms;
}

void Session::set_robot_state(RobotState state, StateSource source) {
  // The latest news wins: a Status, or telemetry flags (which also cover a lost Status).
  const bool changed = robot_state_ != state;
  robot_state_ = state;
  state_source_ = source;
  if (changed)
    emit event(QStringLiteral("robot state %1%2")
                   .arg(QLatin1String(to_string(state)), source == StateSource::kTelemetry
                                                             ? QStringLiteral(" (from telemetry flags)")
                                                             : QString()));
}

void Session::maybe_report_recovery(bool timed_out) {
  if (!recovered_ms_) return;
  QString text = recovered_how_ + QStringLiteral("; robot state ");
  if (state_source_ != StateSource::kNone && robot_state_) {
    text += QLatin1String(to_string(*robot_state_));
    if (state_source_ == StateSource::kStatus && status_ && status_->faults)
      text += QStringLiteral(" (faults: %1)").arg(describe_faults(status_->faults));
    if (state_source_ == StateSource::kTelemetry) text += QStringLiteral(" (from telemetry flags)");
  } else if (timed_out) {
    text += QStringLiteral("unknown (no Status or telemetry since");
    if (robot_state_) text += QStringLiteral("; last known %1").arg(QLatin1String(to_string(*robot_state_)));
    text += ')';
  } else {
    return;
  }
  recovered_ms_.reset();
  emit reconnected(text);
  emit event(text);
}

// ---------------------------------------------------------------------------------------------
// Link state and the transport.

void Session::set_link_state(LinkState state, const QString& reason) {
  if (state == link_state_ && state != LinkState::kHandshaking) return;
  link_state_ = state;
  emit link_state_changed(state, reason);
  emit event(QStringLiteral("link %1: %2").arg(QLatin1String(to_string(state)), reason));
}

void Session::on_transport_error(const QString& message) {
  if (!started_) return;
  handshaken_ = false;
  after_reopen_ = true;
  recovered_ms_.reset();
  if (link_state_ != LinkState::kLost) ++stats_.link_losses;
  set_link_state(LinkState::kLost, message);
}

void Session::on_transport_reopened() {
  if (!started_) return;
  deframer_.reset_partial();
  ++stats_.reconnects;
  after_reopen_ = true;
  emit event(QStringLiteral("device back: %1").arg(transport_.description().text()));
  begin_handshake();
}

// ---------------------------------------------------------------------------------------------
// Upload.

void Session::pump_upload() {
  if (!uploader_ || !upload_active_) return;
  const auto now = static_cast<std::uint32_t>(now_ms());
  for (std::size_t guard = 0; guard < 4 * kMaxTrajectorySamples; ++guard) {
    const auto out = uploader_->poll(now);
    if (!out) break;
    if (out->type == MessageType::kUploadBegin) {
      upload_begin_sent_ms_ = now_ms();
      send(out->begin, robot_address_);
    } else {
      send(out->chunk, robot_address_);
    }
  }
  const std::uint16_t acked = uploader_->acknowledged();
  if (acked != upload_reported_) {
    upload_reported_ = acked;
    emit upload_progress(acked, uploader_->total());
  }
  if (uploader_->state() == UploadSenderState::kDone || uploader_->state() == UploadSenderState::kFailed)
    finish_upload();
}

void Session::finish_upload() {
  upload_active_ = false;
  const std::uint32_t station_hash = uploader_->hash();
  const std::uint32_t robot_hash = upload_result_ ? upload_result_->hash : 0;
  if (uploader_->state() == UploadSenderState::kDone && upload_result_ &&
      upload_result_->outcome == UploadOutcome::kOk && robot_hash == station_hash) {
    emit upload_finished(true, station_hash, robot_hash, QString());
    return;
  }
  QString reason;
  switch (uploader_->failure()) {
    case UploadFailure::kRetriesExhausted:
      reason = QStringLiteral("a chunk was not acknowledged after %1 sends")
                   .arg(config_.upload.max_sends_per_chunk);
      break;
    case UploadFailure::kTimeout:
      reason = QStringLiteral("not complete within %1 ms").arg(config_.upload.overall_timeout_ms);
      break;
    case UploadFailure::kHashMismatch:
      reason = QStringLiteral("the robot's hash %1 differs from the station's %2")
                   .arg(hex32(robot_hash), hex32(station_hash));
      break;
    case UploadFailure::kRefused:
      reason = QStringLiteral("refused by the robot (outcome %1)")
                   .arg(upload_result_ ? static_cast<int>(upload_result_->outcome) : -1);
      if (upload_result_ && upload_result_->outcome == UploadOutcome::kBadBegin)
        reason += QStringLiteral(": it refuses an upload while it runs or comes to rest");
      break;
    case UploadFailure::kNone:
      reason = upload_result_ && robot_hash != station_hash
                   ? QStringLiteral("the robot's hash %1 differs from the station's %2")
                         .arg(hex32(robot_hash), hex32(station_hash))
                   : QStringLiteral("no result from the robot");
      break;
  }
  emit upload_finished(false, station_hash, robot_hash, reason);
}

// ---------------------------------------------------------------------------------------------
// Time.

void Session::update_rates() {
  const std::uint64_t now = now_ms();
  const std::uint64_t dt = now - rate_window_start_ms_;
  if (dt == 0) return;
  const double per_s = 1000.0 / static_cast<double>(dt);
  const LinkCounters& c = deframer_.counters();
  stats_.rx_bytes_per_s = static_cast<double>(c.bytes - rate_rx_bytes_) * per_s;
  stats_.rx_frames_per_s = static_cast<double>(c.good_frames - rate_rx_frames_) * per_s;
  stats_.tx_bytes_per_s = static_cast<double>(stats_.tx_bytes - rate_tx_bytes_) * per_s;
  stats_.bridge.frames_per_s = static_cast<double>(stats_.bridge.frames - rate_bridge_[0]) * per_s;
  stats_.bridge.bytes_per_s = static_cast<double>(stats_.bridge.bytes - rate_bridge_[1]) * per_s;
  stats_.robot.frames_per_s = static_cast<double>(stats_.robot.frames - rate_robot_[0]) * per_s;
  stats_.robot.bytes_per_s = static_cast<double>(stats_.robot.bytes - rate_robot_[1]) * per_s;
  rate_rx_bytes_ = c.bytes;
  rate_rx_frames_ = c.good_frames;
  rate_tx_bytes_ = stats_.tx_bytes;
  rate_bridge_[0] = stats_.bridge.frames;
  rate_bridge_[1] = stats_.bridge.bytes;
  rate_robot_[0] = stats_.robot.frames;
  rate_robot_[1] = stats_.robot.bytes;
  rate_window_start_ms_ = now;
}

void Session::tick() {
  if (!started_) return;
  const std::uint64_t now = now_ms();
  const bool open = transport_.is_open();

  if (open && !handshaken_) {
    if (!after_reopen_ && !handshake_failed_reported_ &&
        now - handshake_started_ms_ > config_.handshake_timeout_ms) {
      handshake_failed_reported_ = true;
      QString why = QStringLiteral("no Hello from robot %1 within %2 s (%3)")
                        .arg(config_.robot_id)
                        .arg(config_.handshake_timeout_ms / 1000.0)
                        .arg(transport_.description().text());
      if (deframer_.counters().bad_version > 0) why += QStringLiteral("; ") + version_mismatch();
      emit handshake_failed(why);
    }
    if (now - last_hello_ms_ >= config_.hello_retry_ms) send_hello();
  }

  const auto heartbeat_period_ms =
      static_cast<std::uint64_t>(std::lround(1000.0 / std::max(config_.heartbeat_hz, 0.1)));
  if (open && handshaken_ && now - last_heartbeat_ms_ >= heartbeat_period_ms) send_heartbeat();

  if (link_state_ == LinkState::kUp && stats_.robot.last_frame_ms &&
      now - *stats_.robot.last_frame_ms > config_.link_lost_ms) {
    ++stats_.link_losses;
    maybe_report_recovery(true);  // a pending "reconnected; ..." is told before the loss
    set_link_state(LinkState::kLost,
                   QStringLiteral("no frame from the robot for %1 s")
                       .arg(static_cast<double>(now - *stats_.robot.last_frame_ms) / 1000.0));
  }

  auto service = [&](std::optional<Request>& request, auto on_timeout) {
    if (!request) return;
    if (now - request->first_sent_ms >= config_.request_timeout_ms) {
      const int sends = request->sends;
      request.reset();
      on_timeout(sends);
      return;
    }
    if (open && now - request->last_sent_ms >= config_.request_retry_ms) resend(*request);
  };
  service(parameter_request_, [this](int sends) {
    emit parameters_failed(QStringLiteral("no Parameters read-back within %1 s (%2 sends)")
                               .arg(config_.request_timeout_ms / 1000.0)
                               .arg(sends));
  });
  service(start_request_, [this](int sends) {
    emit start_failed(QStringLiteral("the robot did not start within %1 s (%2 sends of Start)")
                          .arg(config_.request_timeout_ms / 1000.0)
                          .arg(sends));
  });
  service(stop_request_, [this](int) { emit event(QStringLiteral("Stop not confirmed by the robot")); });
  service(estop_request_,
          [this](int) { emit event(QStringLiteral("EmergencyStop not confirmed by the robot")); });

  if (uploader_ && upload_active_) {
    uploader_->tick(static_cast<std::uint32_t>(now));
    if (open)
      pump_upload();
    else if (uploader_->state() == UploadSenderState::kFailed)
      finish_upload();
  }

  if (recovered_ms_ && now - *recovered_ms_ >= config_.reconnect_state_wait_ms) maybe_report_recovery(true);
  if (now - rate_window_start_ms_ >= config_.rate_window_ms) update_rates();
}

}  // namespace ts::link::station
