#include "trackstation/firmware/robot_app.hpp"

#include <algorithm>
#include <cmath>

#include "trackstation/core/control_laws.hpp"
#include "trackstation/core/controller.hpp"
#include "trackstation/link/sha256.hpp"

namespace ts::firmware::robot {
namespace {

using Real = float;  // the control path in single precision (the Cortex-M4F's FPU)

constexpr std::uint16_t to_mm(float metres) {
  const float mm = std::round(metres * 1000.0f);
  return mm <= 0.0f ? 0 : (mm >= 65535.0f ? 65535 : static_cast<std::uint16_t>(mm));
}

bool positive_finite(float x) {
  return std::isfinite(x) && x > 0.0f;
}

Real move_towards_zero(Real x, Real max_step) {
  if (x > max_step) return x - max_step;
  if (x < -max_step) return x + max_step;
  return 0;
}

/// The command of the law the parameters select (docs/controllers.md), in single precision.
core::BodyVelocityT<Real> tracking_command(const link::ParameterValues& p,
                                           const link::TrajectorySampleWire& ref,
                                           const core::PoseT<Real>& pose,
                                           const core::TrackingErrorT<Real>& e) {
  const core::PoseT<Real> ref_pose{ref.x_m, ref.y_m, ref.theta_rad};
  switch (p.controller) {
    case link::ControllerId::kKanayama:
      return core::kanayama_tracking_law(ref.v_mps, ref.omega_radps, e,
                                         core::KanayamaGainsT<Real>{p.gain_a, p.gain_b, p.gain_c});  // C2
    case link::ControllerId::kPeriodic:
      return core::periodic_tracking_law(ref.v_mps, ref.omega_radps, e,
                                         core::PeriodicGainsT<Real>{p.gain_a, p.gain_b, p.gain_c});  // C3
    case link::ControllerId::kPurePursuit:
      return core::pure_pursuit_law(ref_pose, ref.v_mps, ref.omega_radps, pose,
                                    core::PurePursuitGainsT<Real>{p.gain_a, p.gain_b});  // C5
    case link::ControllerId::kLinear:
    case link::ControllerId::kNonlinear:
      break;
  }
  core::GainsT<Real> gains;
  if (p.gain_mode == link::GainMode::kFixed) {
    gains = {p.gain_a, p.gain_b, p.gain_c};  // Table 1
  } else {
    gains = core::scheduled_gains(p.gain_a, p.gain_b, ref.v_mps, ref.omega_radps);  // Eqs. 21-22
  }
  if (p.controller == link::ControllerId::kNonlinear)
    return core::nonlinear_tracking_law(ref.v_mps, ref.omega_radps, e, gains);  // C1
  return core::linear_tracking_law(ref.v_mps, ref.omega_radps, e, gains);       // Eqs. 13, 17
}

std::uint32_t draw_boot_id(hal::RandomSource& random) {
  const std::uint32_t id = hal::draw_nonzero_u32(random);
  return id != 0 ? id : kFallbackBootId;
}

}  // namespace

RobotApp::RobotApp(const RobotConfig& config, hal::Radio& radio, hal::MotorDriver& motors,
                   hal::Encoders& encoders, hal::RandomSource& random, hal::KeyStorage& keys,
                   hal::SerialPort* bench)
    : config_(config),
      radio_(radio),
      motors_(motors),
      encoders_(encoders),
      random_(random),
      key_storage_(keys),
      bench_(bench),
      wheel_radius_m_(static_cast<Real>(config.geometry.wheel_radius_m)),
      wheel_base_m_(static_cast<Real>(config.geometry.wheel_base_m)),
      boot_id_(draw_boot_id(random)),
      heartbeat_(config.failsafe_timeout_ms),
      odometry_(config.geometry, config.counts_per_wheel_rev) {
  // Defaults: the paper's fixed gains (Table 1), Ts, the motor driver's limits.
  params_.gain_mode = link::GainMode::kFixed;
  params_.gain_a = 0.8f;
  params_.gain_b = 3.0f;
  params_.gain_c = 0.8f;
  params_.sample_time_ms = config.default_sample_time_ms;
  params_.max_wheel_speed_mmps = to_mm(config.max_wheel_speed_mps);
  params_.max_wheel_accel_mmps2 = to_mm(config.max_wheel_accel_mps2);
  load_key();
}

void RobotApp::load_key() {
  keys_.reset();  // wipes the previous schedule
  std::optional<link::LinkKey> key = key_storage_.load();
  if (key) {
    keys_.emplace(*key);
    link::wipe_secret(*key);
  }
}

bool RobotApp::valid(const link::ParameterValues& p) const {
  if (p.sample_time_ms == 0) return false;
  if (p.max_wheel_speed_mmps == 0 || p.max_wheel_speed_mmps > to_mm(config_.max_wheel_speed_mps))
    return false;
  if (p.max_wheel_accel_mmps2 == 0 || p.max_wheel_accel_mmps2 > to_mm(config_.max_wheel_accel_mps2))
    return false;
  switch (p.controller) {
    case link::ControllerId::kKanayama:  // kx, ky, ktheta > 0
    case link::ControllerId::kPeriodic:  // kx, ky, ks > 0
      return p.gain_mode == link::GainMode::kFixed && positive_finite(p.gain_a) &&
             positive_finite(p.gain_b) && positive_finite(p.gain_c);
    case link::ControllerId::kPurePursuit:  // lookahead_m > 0, kv >= 0, gain_c reserved (0)
      return p.gain_mode == link::GainMode::kFixed && positive_finite(p.gain_a) && std::isfinite(p.gain_b) &&
             p.gain_b >= 0.0f && p.gain_c == 0.0f;
    case link::ControllerId::kLinear:
    case link::ControllerId::kNonlinear:
      break;
  }
  if (p.gain_mode == link::GainMode::kFixed)
    return positive_finite(p.gain_a) && positive_finite(p.gain_b) && positive_finite(p.gain_c);
  // Scheduled (Eqs. 21-22): zeta > 0, g > 0, gain_c reserved (0).
  return positive_finite(p.gain_a) && positive_finite(p.gain_b) && p.gain_c == 0.0f;
}

template <typename Msg>
void RobotApp::send(const Msg& msg, std::uint8_t destination) {
  // The payload is encoded in place (at most kMaxRadioPayload bytes: the frame fits one radio payload),
  // then the header and CRC around it.
  std::array<std::uint8_t, link::kRadioPayloadSize> raw;
  const auto n = msg.encode(std::span<std::uint8_t>(raw).subspan(link::kHeaderSize, link::kMaxRadioPayload));
  const link::Header header{link::kProtocolVersion, Msg::kType, address(), destination, sequence_};
  const auto size = n ? link::seal_raw_frame(header, *n, raw) : std::nullopt;
  if (!size) {
    ++counters_.send_failures;
    return;
  }
  ++sequence_;
  if (radio_.send(std::span<const std::uint8_t>(raw).first(*size))) {
    ++counters_.frames_sent;
  } else {
    ++counters_.send_failures;
  }
}

void RobotApp::send_hello(std::uint8_t destination, std::uint32_t station_id, std::uint8_t session_address) {
  link::Hello hello;
  hello.station_id = station_id;
  hello.session_address = session_address;
  hello.firmware_major = kFirmwareMajor;
  hello.firmware_minor = kFirmwareMinor;
  hello.firmware_patch = kFirmwarePatch;
  hello.capabilities = link::capability::kTelemetry | link::capability::kTrajectoryUpload |
                       link::capability::kScheduledGains | link::capability::kControllerSelection |
                       (keys_ ? link::capability::kAuthenticated : 0u);
  hello.robot_id = config_.robot_id;
  hello.boot_id = boot_id_;
  send(hello, destination);
}

void RobotApp::transition(link::RobotState next, std::uint16_t faults) {
  state_ = next;
  faults_ = faults;
  send(link::Status{state_, faults_}, station_address());
}

void RobotApp::report_status(std::uint16_t extra_faults) {
  send(link::Status{state_, static_cast<std::uint16_t>(faults_ | extra_faults)}, station_address());
}

void RobotApp::confirm_emergency_stop() {
  if (estop_requester_ && *estop_requester_ != station_address())
    send(link::Status{state_, faults_}, *estop_requester_);
  estop_requester_.reset();
}

void RobotApp::set_setpoints(float left_radps, float right_radps) {
  setpoint_left_ = left_radps;
  setpoint_right_ = right_radps;
  motors_.set_wheel_speeds(left_radps, right_radps);
}

void RobotApp::begin_stop(std::uint8_t stopping_flags) {
  ramping_ = true;
  stopping_ = true;
  stop_flags_ = stopping_flags;
}

void RobotApp::stop_run() {
  if (state_ == link::RobotState::kRunning) {
    begin_stop(0);
    transition(link::RobotState::kAborted, 0);
  } else {
    report_status(0);
  }
}

// ---------------------------------------------------------------------------------------------

void RobotApp::tick_1ms(std::uint32_t now_ms) {
  if (!said_hello_) {
    said_hello_ = true;
    last_heartbeat_sent_ms_ = now_ms;
    update_odometry(now_ms);  // the encoders' starting counts
    send_hello(link::address::kStation);
  }

  // Received frames (bounded per tick; at most kMaxVerificationsPerTick tags checked).
  verifications_ = 0;
  std::array<std::uint8_t, hal::kRadioMaxPayload> buffer;
  for (int i = 0; i < 16; ++i) {
    const std::size_t n = radio_.receive(buffer);
    if (n == 0) break;
    const link::RawFrameResult parsed = link::parse_raw_frame(std::span<const std::uint8_t>(buffer).first(n));
    if (parsed.error != link::RawFrameError::kNone) {
      ++counters_.frames_rejected;
      continue;
    }
    on_frame(parsed.frame, now_ms);
  }
  if (bench_ != nullptr) poll_bench();
  if (upload_.keyed()) {
    // The keyed digest over the in-order prefix held so far, a bounded share per tick (never all at the
    // end: 4096 samples in one tick would stall the control loop).
    if (const auto result = upload_.advance_digest(link::kDigestSamplesPerTick)) {
      send(*result, station_address());
      if (upload_.state() == link::UploadReceiverState::kComplete && state_ == link::RobotState::kIdle)
        transition(link::RobotState::kLoaded, 0);
    }
  }

  // Safety every millisecond; the common case (nothing to act on) decided here without a call.
  const bool motor_fault = state_ != link::RobotState::kFault && motors_.fault();
  if (motor_fault || estop_pending_ || (state_ == link::RobotState::kRunning && heartbeat_.expired(now_ms)))
    check_safety(now_ms, motor_fault);
  if (ramping_) ramp_step();
  if (owner_id_ != 0 &&
      now_ms - owner_heard_ms_ >= std::min(config_.failsafe_timeout_ms, config_.owner_release_ms))
    check_owner(now_ms);

  if ((state_ == link::RobotState::kRunning || stopping_) &&
      static_cast<std::int32_t>(now_ms - next_sample_ms_) >= 0) {
    update_odometry(now_ms);  // the counts up to this millisecond, for the sample
    control_sample();
    next_sample_ms_ += sample_time_ms_;
  } else if (now_ms - last_odometry_ms_ >= kOdometryPeriodMs) {
    update_odometry(now_ms);
  }

  if (now_ms - last_heartbeat_sent_ms_ >= kHeartbeatPeriodMs) {
    last_heartbeat_sent_ms_ = now_ms;
    send(link::Heartbeat{now_ms, last_station_sequence_}, station_address());
  }
}

void RobotApp::update_odometry(std::uint32_t now_ms) {
  // The counters accumulate between reads (the board's FTM counts in hardware, its 16-bit register is
  // extended at each read: < 2^15 counts between reads, 716 per 10 ms at the profile's top speed), so
  // one read covers every millisecond since the last.
  const hal::EncoderCounts counts = encoders_.read();
  if (!have_counts_) {
    last_counts_ = counts;
    have_counts_ = true;
  }
  const auto dl = static_cast<std::int32_t>(static_cast<std::uint32_t>(counts.left) -
                                            static_cast<std::uint32_t>(last_counts_.left));
  const auto dr = static_cast<std::int32_t>(static_cast<std::uint32_t>(counts.right) -
                                            static_cast<std::uint32_t>(last_counts_.right));
  last_counts_ = counts;
  last_odometry_ms_ = now_ms;
  if (dl == 0 && dr == 0) return;  // at rest: nothing to integrate
  // One exact arc over the counts since the last update (Eq. 6 with the wheel speeds taken constant over
  // the interval, docs/firmware.md "Odometry rate").
  odometry_.update(static_cast<Real>(dl), static_cast<Real>(dr));
  interval_left_counts_ += dl;
  interval_right_counts_ += dr;
}

void RobotApp::check_safety(std::uint32_t now_ms, bool motor_fault) {
  if (motor_fault) {
    set_setpoints(0, 0);
    ramping_ = stopping_ = estop_pending_ = false;
    transition(link::RobotState::kFault, link::fault::kMotorDriver);
    return;
  }
  if (state_ == link::RobotState::kRunning && heartbeat_.expired(now_ms)) {
    begin_stop(link::telemetry_flag::kFailsafe);
    transition(link::RobotState::kAborted, link::fault::kHeartbeatTimeout);
  }
  if (estop_pending_ && state_ != link::RobotState::kRunning) {
    // Not running: no control sample to wait for.
    estop_pending_ = false;
    set_setpoints(0, 0);
    ramping_ = false;
    if (stopping_) stop_flags_ = link::telemetry_flag::kEmergencyStop;
    if (state_ != link::RobotState::kFault) {
      transition(link::RobotState::kAborted, link::fault::kEmergencyStop);
    } else {
      report_status(0);  // already at rest with the motors off: the fault stays, and says so
    }
    confirm_emergency_stop();
  }
}

void RobotApp::ramp_step() {
  // The setpoints to rest within the acceleration limit, one millisecond at a time.
  const Real r = wheel_radius_m_;
  const Real accel_mps2 = static_cast<Real>(params_.max_wheel_accel_mmps2) / Real(1000);
  const Real step_radps = accel_mps2 / r * Real(0.001);
  set_setpoints(move_towards_zero(setpoint_left_, step_radps),
                move_towards_zero(setpoint_right_, step_radps));
  if (setpoint_left_ == 0 && setpoint_right_ == 0) ramping_ = false;
}

namespace {

/// Types a keyed robot takes only keyed (docs/protocol.md "What is authenticated"); an unkeyed Hello is
/// answered with a NonceOffer instead.
bool keyed_only(link::MessageType type) {
  switch (type) {
    case link::MessageType::kHeartbeat:
    case link::MessageType::kSetParameters:
    case link::MessageType::kUploadBegin:
    case link::MessageType::kStart:
    case link::MessageType::kStop:
      return true;
    default:
      return false;
  }
}

}  // namespace

void RobotApp::on_frame(const link::FrameView& frame, std::uint32_t now_ms) {
  const std::uint8_t dest = frame.header.destination;
  if (dest != address() && dest != link::address::kBroadcast) {
    ++counters_.frames_ignored;
    return;
  }
  ++counters_.frames_received;
  const std::uint8_t from = frame.header.source;
  if (frame.header.type == link::MessageType::kProvisionKey) {
    ++counters_.frames_refused;  // a key only over the bench serial port, never from the radio
    return;
  }
  bool from_owner = false;
  if (frame.keyed) {
    if (!accept_keyed(frame, now_ms)) return;
    from_owner = true;  // accepted: from the owner's session address, tag verified
  } else if (keys_) {
    if (keyed_only(frame.header.type)) {
      refuse(link::AuthRefusal::kKeyRequired, frame, now_ms);
      return;
    }
    if (frame.header.type == link::MessageType::kHello) {
      if (const auto hello = link::decode_message<link::Hello>(frame)) {
        if (hello->station_id == 0) {
          send_hello(from);  // a probe, answered, taking nothing
        } else {
          offer_nonce(*hello, from);
        }
      } else {
        ++counters_.frames_malformed;
      }
      return;
    }
    // GetParameters, GetStatus, UploadChunk from the owner's session address, EmergencyStop from
    // anyone. None of them proves the owner alive: only verified frames do.
    from_owner = owner_id_ != 0 && from == owner_address_;
    if (from_owner) {
      last_station_sequence_ = frame.header.sequence;
    } else if (frame.header.type != link::MessageType::kEmergencyStop) {
      ++counters_.frames_refused;
      return;
    }
  } else {
    from_owner = owner_id_ != 0 && from == owner_address_;
    if (from_owner) {
      owner_heard_ms_ = now_ms;
      last_station_sequence_ = frame.header.sequence;
    } else if (frame.header.type != link::MessageType::kHello &&
               frame.header.type != link::MessageType::kEmergencyStop) {
      // Only the owner commands the robot and keeps it alive; a Hello asks for it and an EmergencyStop
      // is obeyed from anyone (stopping is always safe, and the one who sees the danger may not own it).
      ++counters_.frames_refused;
      return;
    }
  }
  // Every message is decoded; one that does not decode (a wrong length, a field out of range) is
  // dropped unanswered and counted. SetParameters of the right length is the exception: its answer
  // tells the station the set was refused.
  bool malformed = false;

  switch (frame.header.type) {
    case link::MessageType::kHello:  // unkeyed, to a robot without a key (a keyed Hello is a claim)
      if (const auto hello = link::decode_message<link::Hello>(frame); hello && !frame.keyed) {
        on_hello(*hello, from, now_ms);
      } else {
        malformed = true;
      }
      break;
    case link::MessageType::kHeartbeat:
      if (!frame.keyed) {
        if (link::decode_message<link::Heartbeat>(frame)) {
          heartbeat_.on_heartbeat(now_ms);
        } else {
          malformed = true;
        }
      } else if (const auto beat = link::decode_message<link::KeyedHeartbeat>(frame)) {
        heartbeat_.on_heartbeat(now_ms);
        // The station names the run it wants: any other (a held-back heartbeat of an earlier run, or
        // none) stops this one.
        if (state_ == link::RobotState::kRunning && beat->run != run_id_) stop_run();
      } else {
        malformed = true;
      }
      break;
    case link::MessageType::kSetParameters:
      if (frame.keyed) {
        on_keyed_parameters(frame, from);
      } else if (const auto set = link::decode_message<link::SetParameters>(frame)) {
        apply_parameters(set->values, from);
      } else if (frame.payload.size() == link::SetParameters::kPayloadSize) {
        // Out of range on the wire (bad gain mode or controller, NaN): an invalid parameter set.
        ++counters_.frames_malformed;
        send(link::Parameters{params_}, from);
        report_status(link::fault::kInvalidParameters);
      } else {
        malformed = true;
      }
      break;
    case link::MessageType::kGetParameters:
      if (link::decode_message<link::GetParameters>(frame)) {
        send(link::Parameters{params_}, from);
      } else {
        malformed = true;
      }
      break;
    case link::MessageType::kGetStatus:
      if (link::decode_message<link::GetStatus>(frame)) {
        report_status(0);
      } else {
        malformed = true;
      }
      break;
    case link::MessageType::kStart:
      if (const auto start = link::decode_message<link::StartRun>(frame)) {
        on_start(*start, now_ms, frame.keyed ? frame.counter : 0);
      } else if (frame.payload.size() == link::StartRun::kPayloadSize) {
        // A start pose that is not finite (NaN, inf): refused as invalid, like such a SetParameters,
        // so that the station learns it at once instead of after its retries.
        ++counters_.frames_malformed;
        report_status(link::fault::kInvalidParameters);
      } else {
        malformed = true;
      }
      break;
    case link::MessageType::kStop:
      if (link::decode_message<link::Stop>(frame)) {
        stop_run();
      } else {
        malformed = true;
      }
      break;
    case link::MessageType::kEmergencyStop:
      if (link::decode_message<link::EmergencyStop>(frame)) {
        estop_pending_ = true;  // acts at the next control sample (at once when not running)
        if (!from_owner) estop_requester_ = from;
      } else {
        malformed = true;
      }
      break;
    case link::MessageType::kUploadBegin: {
      UploadBeginRequest request;
      if (frame.keyed) {
        if (const auto begin = link::decode_message<link::KeyedUploadBegin>(frame)) request.keyed = *begin;
      } else if (const auto begin = link::decode_message<link::UploadBegin>(frame)) {
        request.unkeyed = *begin;
      }
      if (!request.keyed && !request.unkeyed) {
        malformed = true;
        break;
      }
      on_upload_begin(request, from);
      break;
    }
    case link::MessageType::kUploadChunk:
      if (const auto chunk = link::decode_message<link::UploadChunk>(frame)) {
        if (running_or_stopping()) break;
        const bool was_complete = upload_.state() == link::UploadReceiverState::kComplete;
        const auto reply = upload_.on_chunk(*chunk);
        if (reply.ack) send(*reply.ack, from);
        if (reply.result) send(*reply.result, from);
        if (!was_complete && upload_.state() == link::UploadReceiverState::kComplete &&
            state_ == link::RobotState::kIdle) {
          transition(link::RobotState::kLoaded, 0);
        }
      } else {
        malformed = true;
      }
      break;
    default:
      ++counters_.frames_ignored;
      break;
  }
  if (malformed) ++counters_.frames_malformed;
}

void RobotApp::on_upload_begin(const UploadBeginRequest& request, std::uint8_t from) {
  const std::uint8_t upload_id = request.keyed ? request.keyed->upload_id : request.unkeyed->upload_id;
  if (running_or_stopping()) {
    // The running reference must not change under the controller.
    send(link::UploadResult{upload_id, link::UploadOutcome::kBadBegin, 0, 0}, from);
    return;
  }
  const auto reply =
      request.keyed ? upload_.on_begin(*request.keyed, *keys_) : upload_.on_begin(*request.unkeyed);
  if (reply.ack) send(*reply.ack, from);
  if (reply.result) send(*reply.result, from);
  // A new upload replaces the held trajectory; the verified one's UploadBegin again (its UploadResult
  // was lost) or a refused one leaves it held.
  const bool held = upload_.state() == link::UploadReceiverState::kComplete;
  if (!held && (state_ == link::RobotState::kLoaded || state_ == link::RobotState::kFinished ||
                state_ == link::RobotState::kAborted)) {
    transition(link::RobotState::kIdle, 0);  // the held trajectory is gone
  }
}

void RobotApp::apply_parameters(const link::ParameterValues& values, std::uint8_t from) {
  const bool ok = !running_or_stopping() && valid(values);
  if (ok) params_ = values;
  send(link::Parameters{params_}, from);
  if (!ok) report_status(link::fault::kInvalidParameters);
}

void RobotApp::on_keyed_parameters(const link::FrameView& frame, std::uint8_t from) {
  const auto part = link::decode_message<link::ParametersPart>(frame);
  if (!part) {
    parameters_part0_.reset();
    ++counters_.frames_malformed;
    return;
  }
  if (part->part == 0) {
    parameters_part0_ = *part;
    parameters_part0_counter_ = frame.counter;
    return;
  }
  // Part 1 belongs to the part 0 accepted just before it: counters only grow, so one exactly one less
  // than this one was the last keyed frame accepted.
  const bool paired = parameters_part0_ && parameters_part0_counter_ + 1 == frame.counter;
  const std::optional<link::ParametersPart> first = parameters_part0_;
  parameters_part0_.reset();
  if (!paired) {
    ++counters_.frames_malformed;  // a part 1 without its part 0: nothing to apply
    return;
  }
  if (const auto values = link::join_parameters(*first, *part)) {
    apply_parameters(*values, from);
  } else {
    // Out of range on the wire (bad gain mode or controller, NaN): an invalid parameter set.
    ++counters_.frames_malformed;
    send(link::Parameters{params_}, from);
    report_status(link::fault::kInvalidParameters);
  }
}

// ---------------------------------------------------------------------------------------------
// Keyed mode.

std::optional<bool> RobotApp::verify(const link::FrameView& frame, std::uint64_t nonce) {
  if (verifications_ >= link::kMaxVerificationsPerTick) {
    ++counters_.frames_unverified;
    return std::nullopt;
  }
  ++verifications_;
  return link::verify_keyed_frame(frame, nonce, *keys_);
}

void RobotApp::refuse(link::AuthRefusal reason, const link::FrameView& frame, std::uint32_t now_ms) {
  ++counters_.frames_unauthenticated;
  if (refusal_sent_ && now_ms - last_refusal_ms_ < kAuthRefusedIntervalMs) return;
  refusal_sent_ = true;
  last_refusal_ms_ = now_ms;
  send(link::AuthRefused{reason, static_cast<std::uint8_t>(frame.header.type),
                         frame.keyed ? frame.counter : 0},
       frame.header.source);
}

bool RobotApp::accept_keyed(const link::FrameView& frame, std::uint32_t now_ms) {
  if (!keys_) {
    refuse(link::AuthRefusal::kNotKeyed, frame, now_ms);
    return false;
  }
  if (frame.header.type == link::MessageType::kHello) {
    const auto claim = link::decode_message<link::SessionClaim>(frame);
    if (!claim || claim->station_id == 0) {
      ++counters_.frames_malformed;
      return false;
    }
    if (pending_nonce_ == 0 || claim->nonce != pending_nonce_) {
      refuse(link::AuthRefusal::kStaleNonce, frame, now_ms);
      return false;
    }
    const auto verified = verify(frame, pending_nonce_);
    if (!verified) return false;
    if (!*verified) {
      refuse(link::AuthRefusal::kBadTag, frame, now_ms);
      return false;
    }
    on_claim(*claim, frame, now_ms);
    return false;  // handled
  }
  if (session_nonce_ == 0) {
    refuse(link::AuthRefusal::kNoSession, frame, now_ms);
    return false;
  }
  if (frame.counter <= last_counter_) {  // before the tag: it costs nothing
    refuse(link::AuthRefusal::kStaleCounter, frame, now_ms);
    return false;
  }
  if (frame.header.source != owner_address_) {
    ++counters_.frames_refused;  // not the owner's session address, as for unkeyed frames
    return false;
  }
  const auto verified = verify(frame, session_nonce_);
  if (!verified) return false;
  if (!*verified) {
    refuse(link::AuthRefusal::kBadTag, frame, now_ms);
    return false;
  }
  last_counter_ = frame.counter;
  owner_heard_ms_ = now_ms;
  last_station_sequence_ = frame.header.sequence;
  return true;
}

void RobotApp::offer_nonce(const link::Hello& hello, std::uint8_t from) {
  // Two draws of a non-zero u32: a non-zero 64-bit nonce. A source that fails offers none (a hardware
  // fault: the robot cannot be claimed), and the previous offer is gone all the same.
  const std::uint32_t low = hal::draw_nonzero_u32(random_);
  const std::uint32_t high = hal::draw_nonzero_u32(random_);
  if (low == 0 || high == 0) {
    pending_nonce_ = 0;
    return;
  }
  pending_nonce_ = static_cast<std::uint64_t>(high) << 32 | low;
  send(link::NonceOffer{hello.station_id, pending_nonce_, boot_id_}, from);
}

void RobotApp::on_claim(const link::SessionClaim& claim, const link::FrameView& frame, std::uint32_t now_ms) {
  const std::uint64_t nonce = pending_nonce_;
  pending_nonce_ = 0;
  if (owner_id_ != 0 && claim.station_id != owner_id_) {
    // A verified claim while another live station owns the robot: answered as an unkeyed Hello was.
    ++counters_.hellos_refused;
    send_hello(frame.header.source, claim.station_id, 0);
    return;
  }
  session_nonce_ = nonce;
  last_counter_ = frame.counter;
  parameters_part0_.reset();
  last_station_sequence_ = frame.header.sequence;
  take_ownership(claim.station_id, frame.header.source, now_ms);
}

void RobotApp::end_session() {
  session_nonce_ = 0;
  pending_nonce_ = 0;
  last_counter_ = 0;
  parameters_part0_.reset();
}

void RobotApp::poll_bench() {
  std::array<std::uint8_t, kBenchBytesPerTick> bytes;
  const std::size_t n = bench_->read(bytes);
  if (n == 0) return;
  bench_deframer_.feed(std::span<const std::uint8_t>(bytes).first(n),
                       [this](const link::FrameView& frame) { on_provision(frame); });
  // The bench port carries keys (ProvisionKey): after every read, nothing of a finished frame stays in the
  // read buffer or in the deframer, delivered or not (a frame with a bad CRC holds a key too). A frame
  // split across reads stays in the deframer until its rest comes.
  bench_deframer_.wipe_finished_frames();
  link::wipe_secret(std::span<std::uint8_t>(bytes).first(n));
}

void RobotApp::on_provision(const link::FrameView& frame) {
  if (frame.keyed || frame.header.type != link::MessageType::kProvisionKey) {
    ++counters_.frames_ignored;  // the bench port takes ProvisionKey only
    return;
  }
  std::optional<link::ProvisionKey> provision = link::decode_message<link::ProvisionKey>(frame);
  if (!provision) {
    ++counters_.frames_malformed;
    return;
  }
  link::ProvisionResult result{link::ProvisionOutcome::kBusy, 0};
  if (!running_or_stopping()) {
    // The store stalls the K64F's flash for milliseconds: never while running.
    const bool stored = key_storage_.store(provision->key);
    load_key();
    const bool in_force =
        stored && keys_ && link::KeySchedule(provision->key).check_value() == keys_->check_value();
    result.outcome = in_force ? link::ProvisionOutcome::kStored : link::ProvisionOutcome::kStorageFailed;
    result.check_value = in_force ? keys_->check_value() : 0;
    // Whoever held the robot did so under the old key (or none): the session and the ownership go.
    end_session();
    owner_id_ = 0;
  }
  link::wipe_secret(provision->key);
  std::array<std::uint8_t, link::kMaxWireFrameSize> out;
  const auto size = link::encode_message(result, address(), frame.header.source, bench_sequence_, out);
  if (!size || bench_->writable() < *size) {
    ++counters_.send_failures;  // never a partial frame on the line
    return;
  }
  ++bench_sequence_;
  bench_->write(std::span<const std::uint8_t>(out).first(*size));
}

void RobotApp::on_hello(const link::Hello& hello, std::uint8_t from, std::uint32_t now_ms) {
  if (hello.station_id == 0) {  // no station id: a probe, answered, taking nothing
    send_hello(from);
    return;
  }
  if (owner_id_ != 0 && hello.station_id != owner_id_) {
    ++counters_.hellos_refused;
    send_hello(from, hello.station_id, 0);
    return;
  }
  take_ownership(hello.station_id, from, now_ms);
}

void RobotApp::take_ownership(std::uint32_t station_id, std::uint8_t from, std::uint32_t now_ms) {
  bool dropped = false;
  if (owner_id_ == 0) {
    owner_id_ = station_id;
    owner_address_ = next_session_address_;
    next_session_address_ = next_session_address_ == link::address::kSessionLast
                                ? link::address::kSessionFirst
                                : static_cast<std::uint8_t>(next_session_address_ + 1);
    if (owner_id_ != previous_owner_id_) {
      // Another station's trajectory is not this one's to run.
      upload_.clear();
      dropped = state_ == link::RobotState::kLoaded || state_ == link::RobotState::kFinished ||
                state_ == link::RobotState::kAborted;
    }
    previous_owner_id_ = owner_id_;
  }
  owner_heard_ms_ = now_ms;
  send_hello(from, owner_id_, owner_address_);
  // The owner learns at once what the robot is doing (also after a reconnect).
  if (dropped) {
    transition(link::RobotState::kIdle, 0);
  } else {
    report_status(0);
  }
}

void RobotApp::check_owner(std::uint32_t now_ms) {
  if (state_ == link::RobotState::kRunning || stopping_) return;  // the failsafe acts first
  const bool failsafe_stopped = (faults_ & link::fault::kHeartbeatTimeout) != 0 && !ramping_;
  if (failsafe_stopped || now_ms - owner_heard_ms_ >= config_.owner_release_ms) {
    owner_id_ = 0;
    end_session();  // the session (and any pending nonce) ends with the ownership
  }
}

void RobotApp::on_start(const link::StartRun& start, std::uint32_t now_ms, std::uint32_t keyed_counter) {
  const bool startable = state_ == link::RobotState::kLoaded || state_ == link::RobotState::kFinished ||
                         state_ == link::RobotState::kAborted;
  // A keyed robot runs only a trajectory whose keyed digest verified (the CRC hash alone can be forged).
  if (!upload_.holds(start.trajectory_hash) || (keys_ && !upload_.digest_verified())) {
    report_status(link::fault::kTrajectoryHash);
    return;
  }
  if (state_ == link::RobotState::kRunning && keyed_counter != 0 && !stopping_) {
    // The same StartRun again, with a new counter: the station resent it because our Status was lost.
    // Its heartbeats now name the resend's counter, so the run takes it as its id instead of stopping.
    run_id_ = keyed_counter;
    report_status(0);
    return;
  }
  if (!startable || stopping_) {
    report_status(0);
    return;
  }
  if (upload_.sample_time_ms() != params_.sample_time_ms) {
    // The trajectory was sampled at another Ts than the control loop runs at.
    report_status(link::fault::kInvalidParameters);
    return;
  }
  update_odometry(now_ms);  // the counts before the start are not the run's
  odometry_.reset(core::PoseT<Real>{start.initial_x_m, start.initial_y_m, start.initial_theta_rad});
  heartbeat_.on_heartbeat(now_ms);  // a Start proves the station is alive; heartbeats must follow
  interval_left_counts_ = interval_right_counts_ = 0;
  sample_time_ms_ = params_.sample_time_ms;
  sample_index_ = 0;
  next_sample_ms_ = now_ms;  // sample 0 in this tick
  estop_pending_ = false;
  ramping_ = stopping_ = false;
  stop_flags_ = 0;
  run_id_ = keyed_counter;
  transition(link::RobotState::kRunning, 0);
}

void RobotApp::control_sample() {
  const auto samples = upload_.samples();
  const std::size_t n = samples.size();
  if (n == 0) {
    stopping_ = false;
    return;
  }
  const std::size_t k = std::min<std::size_t>(sample_index_, n - 1);
  const link::TrajectorySampleWire& ref = samples[k];
  const core::PoseT<Real> pose = odometry_.pose();
  const core::PoseT<Real> ref_pose{ref.x_m, ref.y_m, ref.theta_rad};
  const core::TrackingErrorT<Real> e = core::tracking_error(ref_pose, pose);  // Eq. 11

  link::TelemetrySample t;
  t.t_ms = static_cast<std::uint32_t>(sample_index_ * sample_time_ms_);
  t.x_m = pose.x_m;
  t.y_m = pose.y_m;
  t.theta_rad = pose.theta_rad;
  t.ref_x_m = ref.x_m;
  t.ref_y_m = ref.y_m;
  t.ref_theta_rad = ref.theta_rad;
  // Measured rim speeds in single precision like the rest of the control step (no soft-float
  // double maths on the target); one interval's counts fit an int32 by far.
  const Real mpc = odometry_.metres_per_count();
  const Real ts_s = static_cast<Real>(sample_time_ms_) / Real(1000);
  t.wheel_left_mps = static_cast<Real>(static_cast<std::int32_t>(interval_left_counts_)) * mpc / ts_s;
  t.wheel_right_mps = static_cast<Real>(static_cast<std::int32_t>(interval_right_counts_)) * mpc / ts_s;
  interval_left_counts_ = interval_right_counts_ = 0;
  t.e1_m = e.e1_m;
  t.e2_m = e.e2_m;
  t.e3_rad = e.e3_rad;
  ++counters_.control_samples;

  if (state_ != link::RobotState::kRunning) {
    // Stopping after an abort: report the ramp until the wheels are at rest.
    const Real r = wheel_radius_m_;
    const auto body =
        core::body_from_wheel_speeds(core::WheelSpeedsT<Real>{setpoint_left_ * r, setpoint_right_ * r},
                                     wheel_base_m_);  // Eqs. 3-4
    t.v_cmd_mps = body.v_mps;
    t.omega_cmd_radps = body.omega_radps;
    const bool at_rest = !ramping_ && std::abs(t.wheel_left_mps) < kRestSpeedMps &&
                         std::abs(t.wheel_right_mps) < kRestSpeedMps;
    t.flags = static_cast<std::uint8_t>(stop_flags_ | (at_rest ? link::telemetry_flag::kAtRest : 0u));
    send_telemetry(t);
    ++sample_index_;
    if (at_rest) stopping_ = false;  // the station is told by the flag: no more ramp samples follow
    return;
  }

  std::uint8_t flags = link::telemetry_flag::kRunning;
  if (estop_pending_) {
    // Emergency stop at this control sample: setpoints to zero at once (the motor driver's own
    // acceleration limit still applies).
    estop_pending_ = false;
    set_setpoints(0, 0);
    ramping_ = false;
    stopping_ = true;
    stop_flags_ = link::telemetry_flag::kEmergencyStop;
    t.flags = link::telemetry_flag::kEmergencyStop;
    send_telemetry(t);
    ++sample_index_;
    transition(link::RobotState::kAborted, link::fault::kEmergencyStop);
    confirm_emergency_stop();
    return;
  }

  const core::BodyVelocityT<Real> command = tracking_command(params_, ref, pose, e);  // the selected law
  t.v_cmd_mps = command.v_mps;
  t.omega_cmd_radps = command.omega_radps;

  const bool last = k + 1 >= n;
  if (!last) {
    // Eqs. 1-2, then rim speed to wheel angular speed, limited to the parameters' speed limit.
    const Real r = wheel_radius_m_;
    const auto wheels = core::wheel_speeds_from_body(command, wheel_base_m_);
    const Real max_radps = static_cast<Real>(params_.max_wheel_speed_mmps) / Real(1000) / r;
    Real left = wheels.left_mps / r, right = wheels.right_mps / r;
    if (std::abs(left) > max_radps || std::abs(right) > max_radps)
      flags |= link::telemetry_flag::kWheelSaturated;
    left = std::clamp(left, -max_radps, max_radps);
    right = std::clamp(right, -max_radps, max_radps);
    set_setpoints(left, right);
  }
  if (last) flags |= link::telemetry_flag::kFinished;
  t.flags = flags;
  send_telemetry(t);
  ++sample_index_;
  if (last) {
    // The last sample's command is reported, not applied (as core's runner): ramp to rest.
    ramping_ = true;
    stopping_ = false;
    transition(link::RobotState::kFinished, 0);
  }
}

void RobotApp::send_telemetry(const link::TelemetrySample& sample) {
  send(link::telemetry_pose(sample), station_address());
  send(link::telemetry_control(sample), station_address());
}

}  // namespace ts::firmware::robot
