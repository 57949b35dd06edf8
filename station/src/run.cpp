#include "trackstation/station/run.hpp"

#include <stdexcept>

#include <QFile>

#include "trackstation/formats/profile_file.hpp"
#include "trackstation/logs/log_writer.hpp"
#include "trackstation/logs/run_log.hpp"
#include "trackstation/logs/session_logger.hpp"
#include "trackstation/station/connection.hpp"

namespace ts::station {

core::Pose RunRequest::initial_pose() const {
  if (initial) return *initial;
  return trajectory.robot_initial.value_or(trajectory.samples.front().pose());
}

std::optional<link::station::RunPlan> plan_run(const RunRequest& request, QString* error) {
  auto fail = [error](const QString& why) {
    if (error) *error = why;
    return std::nullopt;
  };
  const QString problem = link::station::run_plan_problem(request.trajectory);
  if (!problem.isEmpty()) return fail(request.name + QStringLiteral(": ") + problem);
  link::station::RunPlan plan = link::station::make_run_plan(request.trajectory, request.gains,
                                                             request.profile.limits, request.initial_pose());
  try {
    const core::ControllerParameters parameters =
        request.controller == "linear" || request.controller == "nonlinear"
            ? core::parameters_from_gains(request.gains)
            : request.controller_parameters;
    const auto law = link::station::controller_parameters_of(
        request.controller, core::resolved_parameters(request.controller, parameters),
        request.trajectory.sample_time_s, request.profile.limits);
    if (!law)
      return fail(QStringLiteral("the robot firmware does not run %1")
                      .arg(QString::fromStdString(request.controller)));
    plan.parameters = *law;
  } catch (const std::invalid_argument& e) {
    return fail(QString::fromUtf8(e.what()));
  }
  return plan;
}

logs::LogHeader run_log_header(const RunRequest& r, const QString& transport,
                               std::optional<std::uint64_t> seed) {
  const core::Pose initial = r.initial_pose();
  logs::LogHeader h;
  h.source = "run";
  h.app_version = TS_VERSION;
  h.time_base = "wall_clock_since_start";
  h.transport = transport.toStdString();
  h.profile_json = formats::profile_to_json(r.profile);
  logs::set_law(h, r.controller, r.gains, core::resolved_parameters(r.controller, r.controller_parameters));
  h.trajectory_name = r.name.toStdString();
  h.trajectory_file = r.source_file.toStdString();
  h.trajectory_text = r.source_text.toStdString();
  h.sample_time_s = r.trajectory.sample_time_s;
  h.trajectory = logs::trajectory_points(r.trajectory);
  h.trajectory_hash = logs::trajectory_hash_text(r.trajectory);
  h.seed = seed;
  h.initial_x_m = initial.x_m;
  h.initial_y_m = initial.y_m;
  h.initial_theta_rad = initial.theta_rad;
  return h;
}

std::unique_ptr<Run> Run::make(Connection& connection, const RunRequest& request, const RunOptions& options,
                               QString* error) {
  auto plan = plan_run(request, error);
  if (!plan) return nullptr;
  plan->hold_after_upload = options.hold_after_upload;
  plan->reconnect_timeout_ms = options.reconnect_timeout_ms;
  const std::uint16_t ts_ms = plan->sample_time_ms;
  std::unique_ptr<Run> run(new Run);
  run->log_clock_.start();
  run->procedure_ = std::make_unique<link::station::RunProcedure>(connection.session(), std::move(*plan));
  if (options.log_path.isEmpty()) return run;
  Run* r = run.get();
  try {
    run->log_writer_ = std::make_unique<logs::LogWriter>(
        options.log_path, [r] { return static_cast<std::uint64_t>(r->log_clock_.elapsed()); });
  } catch (const logs::LogError& e) {
    if (error) *error = QString::fromStdString(e.what());
    return nullptr;
  }
  run->logger_ = std::make_unique<logs::SessionLogger>(
      *run->log_writer_, connection.session(), *run->procedure_,
      run_log_header(request, connection.transport().description().text(), connection.seed()), ts_ms,
      [r] { return static_cast<std::uint64_t>(r->log_clock_.nsecsElapsed()); });
  return run;
}

Run::~Run() {
  logger_.reset();
  log_writer_.reset();
  procedure_.reset();
}

QString Run::log_path() const {
  return log_writer_ ? log_writer_->path() : QString();
}

bool Run::close_log(bool keep, QString* error) {
  if (!log_writer_) return true;
  const QString path = log_writer_->path();
  bool ok = true;
  try {
    if (logger_) logger_->finish();
  } catch (const logs::LogError& e) {
    ok = false;
    if (error) *error = QString::fromStdString(e.what());
  }
  logger_.reset();
  log_writer_.reset();
  if (!keep) QFile::remove(path);
  return ok;
}

}  // namespace ts::station
