// The main window's replay control: a log opened into the live plots through logs::ReplayPlayer
// with the timeline, closed again, and the offer of a log left open by a crash.
#include "trackstation/ui/window/main_window.hpp"

#include <cmath>

#include <algorithm>

#include <QApplication>
#include <QBoxLayout>
#include <QDockWidget>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSettings>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QVBoxLayout>

#include "trackstation/formats/profile_file.hpp"
#include "trackstation/logs/log_writer.hpp"
#include "trackstation/logs/replay.hpp"
#include "trackstation/ui/live_plots.hpp"
#include "trackstation/ui/replay_timeline.hpp"
#include "trackstation/ui/trajectory_designer.hpp"
#include "trackstation/ui/window/connection_panel.hpp"
#include "trackstation/ui/window/gains_panel.hpp"
#include "trackstation/ui/window/panels.hpp"
#include "trackstation/ui/window/run_panel.hpp"

#include "emergency_stop_filter.hpp"
#include "main_window_settings.hpp"

namespace ts::ui::window {

namespace {

/// The reference of a log's header as a core trajectory (for the plots).
core::Trajectory trajectory_of(const logs::LogHeader& h) {
  core::Trajectory t;
  t.name = h.trajectory_name;
  t.sample_time_s = h.sample_time_s > 0 ? h.sample_time_s : 0.1;
  t.samples.reserve(h.trajectory.size());
  for (const auto& p : h.trajectory)
    t.samples.push_back({p.t_s, p.x_m, p.y_m, p.theta_rad, p.v_mps, p.omega_radps});
  return t;
}

}  // namespace

void MainWindow::check_crash_log() {
  const QString path = settings_.value(kKeyOpenLog).toString();
  if (path.isEmpty()) return;
  if (!QFileInfo::exists(path)) {
    settings_.remove(kKeyOpenLog);
    return;
  }
  // Another TrackStation (another window) is writing it: its live run, not a crash. That window
  // removes the name when its run ends.
  if (logs::log_is_being_written(path)) return;
  crash_log_ = path;
  crash_banner_->show_message(tr("<b>A run log was not closed cleanly</b> (TrackStation ended during a run): "
                                 "%1. Everything up to the "
                                 "crash is readable.")
                                  .arg(path.toHtmlEscaped()),
                              {{tr("Open for replay"),
                                [this] {
                                  QString error;
                                  if (!open_log(crash_log_, &error)) statusBar()->showMessage(error);
                                  settings_.remove(kKeyOpenLog);
                                  crash_banner_->dismiss();
                                }},
                               {tr("Dismiss"), [this] {
                                  settings_.remove(kKeyOpenLog);
                                  crash_banner_->dismiss();
                                }}});
}

bool MainWindow::open_log(const QString& path, QString* error) {
  auto player = std::make_unique<logs::ReplayPlayer>();
  try {
    player->open(path);
  } catch (const logs::LogError& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
  replay_ = std::move(player);
  logs::ReplayPlayer* p = replay_.get();
  plots_->clear();
  if (const logs::LogHeader* h = p->header()) {
    plots_->set_reference(trajectory_of(*h));
    if (!h->profile_json.empty()) {
      try {
        plots_->set_robot_profile(
            formats::parse_profile_json(h->profile_json, path.toStdString() + " (header)"));
      } catch (const std::exception&) {
        // The header's profile is unreadable: the plots keep the current wheel base.
      }
    }
  }
  // Events: the timeline on the log's clock; the plots on the telemetry's (t), shifted by the first
  // sample's log_time - t.
  std::vector<std::pair<double, QString>> on_log, on_telemetry;
  const auto& tel = p->contents().telemetry;
  const double offset_s = tel.empty() || !std::isfinite(tel.front().t)
                              ? 0.0
                              : static_cast<double>(tel.front().log_time_ns) * 1e-9 - tel.front().t;
  for (const auto& e : p->events()) {
    const double t = static_cast<double>(e.log_time_ns) * 1e-9;
    const QString label = QString::fromStdString(e.kind);
    on_log.emplace_back(t, QString::fromStdString(e.kind + ": " + e.text));
    if (e.kind != "info") on_telemetry.emplace_back(t - offset_s, label);
  }
  plots_->set_events(on_telemetry);
  plots_->set_follow(true);
  plots_->set_cursor_time(std::nan(""));
  timeline_->set_range(0, p->duration_s());
  timeline_->set_events(on_log);
  timeline_->set_time(0);
  timeline_->set_playing(false);
  timeline_->setProperty("log_path", path);
  p->set_speed(timeline_->speed());
  timeline_->show();
  connect(p, &logs::ReplayPlayer::telemetry, plots_,
          [this](const link::TelemetrySample& s, const logs::TelemetryRecord&) { plots_->append(s); });
  connect(p, &logs::ReplayPlayer::reset, plots_, [this] { plots_->clear(); });
  connect(p, &logs::ReplayPlayer::time_changed, timeline_, &ReplayTimeline::set_time);
  connect(p, &logs::ReplayPlayer::playing_changed, timeline_, &ReplayTimeline::set_playing);
  connect(p, &logs::ReplayPlayer::event_reached, events_, [this](const logs::EventRecord& e) {
    events_->add(QStringLiteral("replay"), QString::fromStdString(e.kind + ": " + e.text));
  });
  QString warn;
  for (const auto& w : p->warnings()) warn += QString::fromStdString(w) + QLatin1Char('\n');
  replay_banner_->show_message(
      tr("<b>Replaying</b> %1 (%2 s, %3 telemetry samples)%4")
          .arg(path.toHtmlEscaped())
          .arg(p->duration_s(), 0, 'f', 1)
          .arg(tel.size())
          .arg(warn.isEmpty() ? QString()
                              : tr("; the log is damaged or cut: ") + warn.trimmed().toHtmlEscaped()),
      {{tr("Back to live"), [this] { close_replay(); }}});
  events_->add(QStringLiteral("log"), tr("replaying %1").arg(path));
  update_title();
  return true;
}

void MainWindow::close_replay() {
  if (!replay_) return;
  replay_.reset();
  timeline_->hide();
  replay_banner_->dismiss();
  plots_->clear();
  plots_->set_events({});
  plots_->set_robot_profile(designer_->robot_profile());
  plots_->set_reference(designer_->trajectory());
  update_title();
}

}  // namespace ts::ui::window
