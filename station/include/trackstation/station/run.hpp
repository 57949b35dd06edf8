#pragma once
// The composition root, part 2: one run on a Connection. From a RunRequest (the trajectory, the law,
// the robot) it builds the RunPlan (link::station::make_run_plan with the law on the wire), the
// link::station::RunProcedure on the connection's Session, and, with a log path, the run log
// (logs::SessionLogger on a new logs::LogWriter, its times wall clock since the run was made).
// `trackstation run` and the GUI's StationController both run through here.
//
// Thread: the Qt main thread. The Connection must outlive the Run.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <QElapsedTimer>
#include <QString>

#include "trackstation/core/controller.hpp"
#include "trackstation/core/controller_registry.hpp"
#include "trackstation/core/kinematics.hpp"
#include "trackstation/core/robot_profile.hpp"
#include "trackstation/core/trajectory.hpp"
#include "trackstation/link/station/run_procedure.hpp"
#include "trackstation/logs/log_records.hpp"

namespace ts::logs {
class LogWriter;
class SessionLogger;
}  // namespace ts::logs

namespace ts::station {

class Connection;

/// One run: the trajectory, its source, the law and the robot.
struct RunRequest {
  core::Trajectory trajectory;
  QString name;         ///< short name: titles and the log file's stem ("paper_square")
  QString source_file;  ///< the file it was loaded from or saved to (may be empty)
  QString source_text;  ///< the trajectory JSON (kept in the log's header)
  core::GainMode gains = core::FixedGains{};
  /// The law the robot runs (core's registry name) and its parameters; linear/nonlinear use `gains`.
  std::string controller = "linear";
  core::ControllerParameters controller_parameters;
  core::RobotProfile profile;
  std::optional<core::Pose> initial;  ///< default: the trajectory's robot_initial, else its first pose
  /// The start pose: `initial`, else the trajectory's robot_initial, else its first pose.
  core::Pose initial_pose() const;
};

struct RunOptions {
  bool hold_after_upload = false;              ///< RunPlan::hold_after_upload (the GUI's Start button)
  std::uint32_t reconnect_timeout_ms = 10000;  ///< RunPlan::reconnect_timeout_ms
  QString log_path;                            ///< the run log, a new file; empty: no log
};

/// The plan of `request`: make_run_plan with the law's ControllerId and gains on the wire. nullopt
/// with *error when the trajectory cannot run on the robot (run_plan_problem), the firmware does not
/// run the law, or its parameters are bad.
std::optional<link::station::RunPlan> plan_run(const RunRequest& request, QString* error);

/// The run log's header (the firmware version is added by the SessionLogger when the robot says Hello).
logs::LogHeader run_log_header(const RunRequest& request, const QString& transport,
                               std::optional<std::uint64_t> seed);

class Run {
 public:
  /// null with *error as plan_run, or when the log file cannot be created.
  static std::unique_ptr<Run> make(Connection& connection, const RunRequest& request,
                                   const RunOptions& options, QString* error);
  ~Run();
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;

  link::station::RunProcedure& procedure() { return *procedure_; }
  const link::station::RunPlan& plan() const { return procedure_->plan(); }
  /// The open log's path (empty when there is none or it is closed).
  QString log_path() const;
  /// Finishes the log (LogWriter closed) and, unless `keep`, removes the file. false with *error when
  /// a write failed (the records before it are in the file). Nothing to do without an open log.
  bool close_log(bool keep, QString* error);

 private:
  Run() = default;

  QElapsedTimer log_clock_;
  std::unique_ptr<link::station::RunProcedure> procedure_;
  std::unique_ptr<logs::LogWriter> log_writer_;
  std::unique_ptr<logs::SessionLogger> logger_;  // destroyed first
};

}  // namespace ts::station
