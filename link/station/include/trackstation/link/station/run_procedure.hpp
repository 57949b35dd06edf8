#pragma once
// One run, end to end, on top of a Session: handshake -> set parameters and verify the read-back ->
// upload the trajectory and verify the robot's hash -> StartRun{hash, initial pose} -> wait for the
// robot to finish. Used by `trackstation run` and the GUI; the Transport under the session may be a
// serial port or the in-process simulated robot.
//
// With RunPlan::hold_after_upload (the GUI's separate Upload and Start), the procedure stops in
// kReady once the upload is verified, until start() sends StartRun.
//
// After the handshake, a robot still coming to rest from a stopped run (it refuses parameters and
// uploads until then) is waited for, up to rest_timeout_ms (a Start right after an emergency stop).
//
// Failures end the procedure with done(false, reason), reason one line: no handshake, parameters
// not read back equal, upload failed or rejected, start refused, the robot aborted or faulted or
// restarted after the handshake ("robot restarted (boot id 0x... -> 0x...)": what was set up is gone), the
// link lost and not back within reconnect_timeout_ms (transport time), no telemetry for
// telemetry_silence_ms while running. Link loss that recovers is only reported (phase detail); the
// run goes on if the robot is still running.
//
// Thread: the Qt main thread. The Session must outlive the procedure.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <QObject>
#include <QString>
#include <QTimer>

#include "trackstation/core/controller.hpp"
#include "trackstation/core/kinematics.hpp"
#include "trackstation/core/robot_profile.hpp"
#include "trackstation/core/trajectory.hpp"
#include "trackstation/link/station/session.hpp"

namespace ts::link::station {

struct RunPlan {
  ParameterValues parameters;
  std::vector<TrajectorySampleWire> samples;
  std::uint16_t sample_time_ms = 100;
  float initial_x_m = 0, initial_y_m = 0, initial_theta_rad = 0;
  std::uint32_t reconnect_timeout_ms = 10000;  ///< [ms] transport time from "link lost"
  /// [ms] while running with the link up: no telemetry for this long (and at least 10 Ts) means the
  /// robot is not running any more (e.g. its failsafe stopped it while the link was down and the
  /// Status saying so was lost).
  std::uint32_t telemetry_silence_ms = 3000;
  /// [ms] transport time: after the handshake, a robot still coming to rest from a stopped run
  /// (Session::robot_stopping) is waited for this long before the run fails.
  std::uint32_t rest_timeout_ms = 10000;
  /// Stop in kReady after the verified upload; start() continues (the GUI's Start button).
  bool hold_after_upload = false;
};

/// The robot's parameters for a gain mode, the sample time and the wheel limits (floats as sent in
/// binary32, speeds in mm/s and mm/s^2 rounded and clamped to u16).
ParameterValues parameters_of(const core::GainMode& gains, double ts_s, const core::RobotLimits& limits);
/// The parameters of law `name` (core's registry: linear, nonlinear, kanayama, periodic,
/// pure-pursuit) with its resolved parameters (core::resolved_parameters) on the wire: its
/// ControllerId and gain_a..c as docs/protocol.md maps them, Ts and the wheel limits as
/// parameters_of. nullopt for a law the firmware does not run (mpc). Throws std::invalid_argument
/// like core::gains_from_parameters for bad linear/nonlinear parameters.
std::optional<ParameterValues> controller_parameters_of(
    const std::string& name, const std::map<std::string, double, std::less<>>& resolved, double ts_s,
    const core::RobotLimits& limits);
/// Why `trajectory` cannot run on the robot as it is (empty: it can): no samples, more than
/// kMaxTrajectorySamples, or a sample time that is not a whole number of ms in 1..65535.
QString run_plan_problem(const core::Trajectory& trajectory);
/// The plan of one run: parameters_of(gains, Ts, limits), the samples in binary32, Ts in ms and the
/// initial pose. The trajectory must have no run_plan_problem().
RunPlan make_run_plan(const core::Trajectory& trajectory, const core::GainMode& gains,
                      const core::RobotLimits& limits, const core::Pose& initial);

enum class RunPhase : std::uint8_t {
  kIdle,
  kHandshake,
  kParameters,
  kUpload,
  kReady,  ///< upload verified, waiting for start() (hold_after_upload only)
  kStarting,
  kRunning,
  kFinished,
  kFailed
};
const char* to_string(RunPhase phase);

class RunProcedure : public QObject {
  Q_OBJECT
 public:
  RunProcedure(Session& session, RunPlan plan, QObject* parent = nullptr);
  ~RunProcedure() override;

  /// Starts the session (opens the transport). false, with failure(), if it cannot open; no done().
  bool begin();
  RunPhase phase() const { return phase_; }
  const QString& failure() const { return failure_; }
  /// The station's trajectory hash (known once the upload has begun).
  std::optional<std::uint32_t> hash() const { return hash_; }
  const RunPlan& plan() const { return plan_; }
  /// Ends the procedure now as failed (e.g. the caller's overall timeout); the robot is told to stop.
  void abort(const QString& reason);
  /// In kReady: sends StartRun (kStarting follows). false in any other phase.
  bool start();

 signals:
  void phase_changed(ts::link::station::RunPhase phase, const QString& detail);
  void upload_progress(int acknowledged, int total);
  void done(bool ok, const QString& reason);

 private:
  void set_phase(RunPhase phase, const QString& detail);
  void fail(const QString& reason);
  void succeed(const QString& detail);
  void check_robot_state();
  void check_link();
  void set_parameters(const QString& answered);

  Session& session_;
  RunPlan plan_;
  RunPhase phase_ = RunPhase::kIdle;
  QString failure_;
  std::optional<std::uint32_t> hash_;
  std::uint32_t verified_hash_ = 0;
  std::optional<std::uint64_t> lost_since_ms_;
  std::optional<std::uint64_t> rest_wait_since_ms_;  // handshake done, the robot still coming to rest
  std::uint64_t last_telemetry_ms_ = 0;              // or the start of the running phase
  QTimer timer_;
  std::vector<QMetaObject::Connection> connections_;
};

}  // namespace ts::link::station
