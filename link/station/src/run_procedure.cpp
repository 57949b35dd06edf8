#include "trackstation/link/station/run_procedure.hpp"

#include <algorithm>
#include <cmath>

#include "trackstation/core/controller_registry.hpp"

namespace ts::link::station {

const char* to_string(RunPhase phase) {
  switch (phase) {
    case RunPhase::kIdle:
      return "idle";
    case RunPhase::kHandshake:
      return "handshake";
    case RunPhase::kParameters:
      return "parameters";
    case RunPhase::kUpload:
      return "upload";
    case RunPhase::kReady:
      return "ready";
    case RunPhase::kStarting:
      return "starting";
    case RunPhase::kRunning:
      return "running";
    case RunPhase::kFinished:
      return "finished";
    case RunPhase::kFailed:
      return "failed";
  }
  return "?";
}

namespace {
std::uint16_t to_u16(double value) {
  return static_cast<std::uint16_t>(std::clamp(std::lround(value), 0L, 65535L));
}
}  // namespace

ParameterValues parameters_of(const core::GainMode& gains, double ts_s, const core::RobotLimits& limits) {
  ParameterValues p;
  if (const auto* f = std::get_if<core::FixedGains>(&gains)) {
    p.gain_mode = GainMode::kFixed;
    p.gain_a = static_cast<float>(f->k1);
    p.gain_b = static_cast<float>(f->k2);
    p.gain_c = static_cast<float>(f->k3);
  } else {
    const auto& g = std::get<core::ScheduledGains>(gains);
    p.gain_mode = GainMode::kScheduled;
    p.gain_a = static_cast<float>(g.zeta);
    p.gain_b = static_cast<float>(g.g);
    p.gain_c = 0;
  }
  p.sample_time_ms = to_u16(ts_s * 1000.0);
  p.max_wheel_speed_mmps = to_u16(limits.max_wheel_speed_mps * 1000.0);
  p.max_wheel_accel_mmps2 = to_u16(limits.max_wheel_accel_mps2 * 1000.0);
  return p;
}

std::optional<ParameterValues> controller_parameters_of(
    const std::string& name, const std::map<std::string, double, std::less<>>& resolved, double ts_s,
    const core::RobotLimits& limits) {
  const auto at = [&](const char* key) {
    const auto it = resolved.find(key);
    return it == resolved.end() ? 0.0f : static_cast<float>(it->second);
  };
  if (name == "linear" || name == "nonlinear") {
    ParameterValues p = parameters_of(core::gains_from_parameters(name, resolved), ts_s, limits);
    p.controller = name == "linear" ? ControllerId::kLinear : ControllerId::kNonlinear;
    return p;
  }
  ParameterValues p = parameters_of(core::FixedGains{}, ts_s, limits);
  p.gain_mode = GainMode::kFixed;
  if (name == "kanayama") {
    p.controller = ControllerId::kKanayama;
    p.gain_a = at("kx");
    p.gain_b = at("ky");
    p.gain_c = at("ktheta");
  } else if (name == "periodic") {
    p.controller = ControllerId::kPeriodic;
    p.gain_a = at("kx");
    p.gain_b = at("ky");
    p.gain_c = at("ks");
  } else if (name == "pure-pursuit") {
    p.controller = ControllerId::kPurePursuit;
    p.gain_a = at("lookahead_m");
    p.gain_b = at("kv");
    p.gain_c = 0;
  } else {
    return std::nullopt;
  }
  return p;
}

QString run_plan_problem(const core::Trajectory& trajectory) {
  if (trajectory.samples.empty()) return QStringLiteral("the trajectory has no samples");
  if (trajectory.samples.size() > kMaxTrajectorySamples)
    return QStringLiteral("%1 samples; the robot holds at most %2 (use a longer sample time)")
        .arg(trajectory.samples.size())
        .arg(kMaxTrajectorySamples);
  const double ts_ms = trajectory.sample_time_s * 1000.0;
  if (!std::isfinite(ts_ms) || std::abs(ts_ms - std::round(ts_ms)) > 1e-6 || ts_ms < 1 || ts_ms > 65535)
    return QStringLiteral("the robot's sample time is a whole number of milliseconds (1..65535), got %1 s")
        .arg(trajectory.sample_time_s, 0, 'g', 6);
  return {};
}

RunPlan make_run_plan(const core::Trajectory& trajectory, const core::GainMode& gains,
                      const core::RobotLimits& limits, const core::Pose& initial) {
  RunPlan plan;
  plan.parameters = parameters_of(gains, trajectory.sample_time_s, limits);
  plan.sample_time_ms = to_u16(trajectory.sample_time_s * 1000.0);
  plan.samples.reserve(trajectory.samples.size());
  for (const core::ReferenceSample& r : trajectory.samples) {
    plan.samples.push_back({static_cast<float>(r.x_m), static_cast<float>(r.y_m),
                            static_cast<float>(r.theta_rad), static_cast<float>(r.v_mps),
                            static_cast<float>(r.omega_radps)});
  }
  plan.initial_x_m = static_cast<float>(initial.x_m);
  plan.initial_y_m = static_cast<float>(initial.y_m);
  plan.initial_theta_rad = static_cast<float>(initial.theta_rad);
  return plan;
}

RunProcedure::RunProcedure(Session& session, RunPlan plan, QObject* parent)
    : QObject(parent), session_(session), plan_(std::move(plan)) {
  auto c = [this](auto... args) { connections_.push_back(QObject::connect(args...)); };
  c(&session_, &Session::handshake_done, this, [this](const Hello& h) {
    if (phase_ != RunPhase::kHandshake || rest_wait_since_ms_) return;
    const QString answered = QStringLiteral("robot %1 answered (firmware %2.%3.%4)")
                                 .arg(h.robot_id)
                                 .arg(h.firmware_major)
                                 .arg(h.firmware_minor)
                                 .arg(h.firmware_patch);
    if (session_.robot_stopping()) {
      // After a stopped run the robot refuses parameters and uploads until its wheels are at rest.
      rest_wait_since_ms_ = session_.now_ms();
      emit phase_changed(phase_, answered + QStringLiteral("; waiting for it to come to rest"));
      return;
    }
    set_parameters(answered);
  });
  c(&session_, &Session::handshake_failed, this, [this](const QString& why) {
    if (phase_ == RunPhase::kHandshake) fail(QStringLiteral("no handshake: ") + why);
  });
  c(&session_, &Session::parameters_read_back, this,
    [this](const ParameterValues&, bool equal, const QString& diffs) {
      if (phase_ != RunPhase::kParameters) return;
      if (!equal) {
        fail(QStringLiteral("parameters not read back equal: ") + diffs);
        return;
      }
      set_phase(RunPhase::kUpload,
                QStringLiteral("parameters verified; uploading %1 samples").arg(plan_.samples.size()));
      hash_ = trajectory_hash(plan_.sample_time_ms, plan_.samples);
      if (!session_.upload(plan_.samples, plan_.sample_time_ms))
        fail(QStringLiteral("the trajectory cannot be uploaded (%1 samples, at most %2)")
                 .arg(plan_.samples.size())
                 .arg(kMaxTrajectorySamples));
    });
  c(&session_, &Session::parameters_failed, this, [this](const QString& why) {
    if (phase_ == RunPhase::kParameters) fail(QStringLiteral("parameters: ") + why);
  });
  c(&session_, &Session::upload_progress, this, [this](int a, int t) { emit upload_progress(a, t); });
  c(&session_, &Session::upload_finished, this,
    [this](bool ok, std::uint32_t station_hash, std::uint32_t robot_hash, const QString& why) {
      if (phase_ != RunPhase::kUpload) return;
      if (!ok) {
        fail(QStringLiteral("upload failed: ") + why);
        return;
      }
      const QString verified = QStringLiteral("upload verified (hash 0x%1 = robot's 0x%2)")
                                   .arg(station_hash, 8, 16, QLatin1Char('0'))
                                   .arg(robot_hash, 8, 16, QLatin1Char('0'));
      verified_hash_ = station_hash;
      if (plan_.hold_after_upload) {
        set_phase(RunPhase::kReady, verified + QStringLiteral("; ready to start"));
        return;
      }
      set_phase(RunPhase::kStarting, verified + QStringLiteral("; starting"));
      session_.start_run(station_hash, plan_.initial_x_m, plan_.initial_y_m, plan_.initial_theta_rad);
    });
  c(&session_, &Session::run_started, this, [this] {
    if (phase_ == RunPhase::kStarting) set_phase(RunPhase::kRunning, QStringLiteral("robot running"));
  });
  c(&session_, &Session::start_failed, this, [this](const QString& why) {
    if (phase_ == RunPhase::kStarting) fail(QStringLiteral("start failed: ") + why);
  });
  c(&session_, &Session::status_received, this, [this](const Status&) { check_robot_state(); });
  c(&session_, &Session::telemetry, this, [this](const TelemetrySample&) {
    last_telemetry_ms_ = session_.now_ms();
    check_robot_state();
  });
  c(&session_, &Session::link_state_changed, this, [this](LinkState state, const QString& why) {
    if (phase_ == RunPhase::kIdle || phase_ == RunPhase::kFinished || phase_ == RunPhase::kFailed) return;
    if (state == LinkState::kLost) {
      if (!lost_since_ms_) lost_since_ms_ = session_.now_ms();
      emit phase_changed(phase_, QStringLiteral("link lost: ") + why);
    } else if (state == LinkState::kUp) {
      lost_since_ms_.reset();
      last_telemetry_ms_ = session_.now_ms();  // telemetry silence counts from the link's return
    }
  });
  c(&session_, &Session::reconnected, this, [this](const QString& text) {
    if (phase_ == RunPhase::kFinished || phase_ == RunPhase::kFailed) return;
    emit phase_changed(phase_, text);
    check_robot_state();
  });
  c(&session_, &Session::robot_restarted, this, [this](const QString& reason, bool) {
    // What the procedure set up on the robot (parameters, the verified upload, the run) is gone.
    if (phase_ == RunPhase::kIdle || phase_ == RunPhase::kHandshake || phase_ == RunPhase::kFinished ||
        phase_ == RunPhase::kFailed)
      return;
    fail(reason);
  });
  c(&session_.transport(), &Transport::time_advanced, this, [this] { check_link(); });
  timer_.setInterval(50);
  timer_.callOnTimeout(this, &RunProcedure::check_link);
}

RunProcedure::~RunProcedure() {
  for (auto& c : connections_) QObject::disconnect(c);
}

bool RunProcedure::begin() {
  set_phase(RunPhase::kHandshake,
            QStringLiteral("opening %1").arg(session_.transport().description().text()));
  if (!session_.start()) {
    phase_ = RunPhase::kFailed;
    failure_ = QStringLiteral("cannot open the device: ") + session_.transport().error_string();
    return false;
  }
  timer_.start();
  return true;
}

void RunProcedure::abort(const QString& reason) {
  if (phase_ == RunPhase::kRunning || phase_ == RunPhase::kStarting) session_.stop_run();
  fail(reason);
}

bool RunProcedure::start() {
  if (phase_ != RunPhase::kReady) return false;
  set_phase(RunPhase::kStarting,
            QStringLiteral("starting (hash 0x%1)").arg(verified_hash_, 8, 16, QLatin1Char('0')));
  session_.start_run(verified_hash_, plan_.initial_x_m, plan_.initial_y_m, plan_.initial_theta_rad);
  return true;
}

void RunProcedure::set_phase(RunPhase phase, const QString& detail) {
  if (phase == RunPhase::kRunning) last_telemetry_ms_ = session_.now_ms();
  phase_ = phase;
  emit phase_changed(phase, detail);
}

void RunProcedure::fail(const QString& reason) {
  if (phase_ == RunPhase::kFinished || phase_ == RunPhase::kFailed) return;
  timer_.stop();
  failure_ = reason;
  set_phase(RunPhase::kFailed, reason);
  emit done(false, reason);
}

void RunProcedure::succeed(const QString& detail) {
  if (phase_ == RunPhase::kFinished || phase_ == RunPhase::kFailed) return;
  timer_.stop();
  set_phase(RunPhase::kFinished, detail);
  emit done(true, detail);
}

void RunProcedure::check_robot_state() {
  if (phase_ != RunPhase::kRunning && phase_ != RunPhase::kStarting) return;
  if (session_.robot_state_source() == StateSource::kNone) return;  // not heard since a reconnect
  const auto state = session_.robot_state();
  if (!state) return;
  const auto status = session_.robot_status();
  const QString faults = status && status->faults
                             ? QStringLiteral(" (faults: %1)").arg(describe_faults(status->faults))
                             : QString();
  switch (*state) {
    case RobotState::kFinished:
      if (phase_ == RunPhase::kRunning) succeed(QStringLiteral("robot finished the trajectory"));
      break;
    case RobotState::kAborted:
    case RobotState::kFault:
      if (phase_ == RunPhase::kRunning)
        fail(QStringLiteral("robot %1%2").arg(QLatin1String(to_string(*state)), faults));
      break;
    default:
      break;
  }
}

void RunProcedure::set_parameters(const QString& answered) {
  rest_wait_since_ms_.reset();
  set_phase(RunPhase::kParameters, answered + QStringLiteral("; setting parameters"));
  session_.set_parameters(plan_.parameters);
}

void RunProcedure::check_link() {
  if (phase_ == RunPhase::kIdle || phase_ == RunPhase::kFinished || phase_ == RunPhase::kFailed) return;
  const std::uint64_t now = session_.now_ms();
  if (lost_since_ms_) {
    if (now - *lost_since_ms_ > plan_.reconnect_timeout_ms)
      fail(
          QStringLiteral("link lost and not recovered within %1 s").arg(plan_.reconnect_timeout_ms / 1000.0));
    return;
  }
  if (rest_wait_since_ms_ && phase_ == RunPhase::kHandshake) {
    if (!session_.robot_stopping()) {
      set_parameters(QStringLiteral("robot at rest"));
    } else if (now - *rest_wait_since_ms_ > plan_.rest_timeout_ms) {
      fail(QStringLiteral(
               "the robot did not come to rest within %1 s of its stop (it still sends stop telemetry)")
               .arg(plan_.rest_timeout_ms / 1000.0));
    }
    return;
  }
  const std::uint64_t silence_ms =
      std::max<std::uint64_t>(plan_.telemetry_silence_ms, 10ull * plan_.sample_time_ms);
  if (phase_ == RunPhase::kRunning && session_.link_state() == LinkState::kUp &&
      now - last_telemetry_ms_ > silence_ms) {
    const auto state = session_.robot_state();
    fail(QStringLiteral("the robot is not running: no telemetry for %1 s with the link up (state %2%3)")
             .arg(static_cast<double>(now - last_telemetry_ms_) / 1000.0)
             .arg(session_.robot_state_source() == StateSource::kNone ? QStringLiteral("unknown, last known ")
                                                                      : QString())
             .arg(QLatin1String(state ? to_string(*state) : "unknown")));
  }
}

}  // namespace ts::link::station
