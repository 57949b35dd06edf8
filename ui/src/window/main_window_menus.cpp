// The main window's menus and the dialogs they open (open a log, export a plot).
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

void MainWindow::build_menus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  for (QAction* a : designer_->file_actions()) file->addAction(a);
  file->addSeparator();
  QAction* open_log = file->addAction(tr("Open &log for replay..."), this, &MainWindow::open_log_dialog);
  open_log->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_L));
  QAction* live = file->addAction(tr("Back to &live view"), this, &MainWindow::close_replay);
  live->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_L));
  QMenu* exports = file->addMenu(tr("&Export plot"));
  exports->addAction(tr("&XY path..."), this, [this] { export_plot_dialog(QStringLiteral("xy")); });
  exports->addAction(tr("&Velocities..."), this, [this] { export_plot_dialog(QStringLiteral("velocity")); });
  exports->addAction(tr("&Errors..."), this, [this] { export_plot_dialog(QStringLiteral("errors")); });
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  for (QAction* a : designer_->edit_actions()) edit->addAction(a);

  QMenu* run = menuBar()->addMenu(tr("&Run"));
  run->addAction(tr("&Connect"), this, [this] { connection_->connect_chosen(); });
  run->addAction(tr("&Disconnect"), this, [this] { controller_.disconnect_from(); });
  run->addSeparator();
  run->addAction(tr("&Upload   (Ctrl+U)"), this, [this] { run_->upload(); });
  run->addAction(tr("&Start   (Ctrl+R)"), this, [this] { start_run(); });
  run->addAction(tr("S&top   (Ctrl+.)"), this, [this] { run_->stop(); });
  run->addAction(tr("&EMERGENCY STOP   (Esc, Space)"), this, &MainWindow::emergency_stop);

  QMenu* view = menuBar()->addMenu(tr("&View"));
  for (QDockWidget* d : findChildren<QDockWidget*>()) view->addAction(d->toggleViewAction());
  view->addSeparator();
  QAction* follow = view->addAction(tr("&Follow the newest sample"));
  follow->setCheckable(true);
  follow->setChecked(plots_->follow());
  connect(follow, &QAction::toggled, plots_, &LivePlots::set_follow);
  connect(plots_, &LivePlots::follow_changed, follow, &QAction::setChecked);
  view->addAction(tr("&Reset plot view"), plots_, &LivePlots::reset_view);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&Keyboard shortcuts"), this, [this] {
    QMessageBox::information(
        this, tr("Keyboard shortcuts"),
        tr("<table>"
           "<tr><td><b>Esc</b></td><td>EMERGENCY STOP, whatever has focus</td></tr>"
           "<tr><td><b>Space</b></td><td>EMERGENCY STOP, unless typing in a text field</td></tr>"
           "<tr><td>Ctrl+U</td><td>Upload (parameters, trajectory, hash check)</td></tr>"
           "<tr><td>Ctrl+R</td><td>Start (uploads first when needed)</td></tr>"
           "<tr><td>Ctrl+.</td><td>Stop (ramp to rest)</td></tr>"
           "<tr><td>Ctrl+L</td><td>Open a log for replay; Ctrl+Shift+L back to live</td></tr>"
           "<tr><td>Ctrl+N, O, S, I</td><td>Trajectory: new, open, save, import CSV</td></tr>"
           "<tr><td>Ctrl+Z, Ctrl+Shift+Z</td><td>Undo, redo in the designer</td></tr>"
           "</table>"));
  });
}

void MainWindow::open_log_dialog() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Open a run log"), controller_.log_dir(),
                                                    tr("Run logs (*.mcap);;All files (*)"));
  if (path.isEmpty()) return;
  QString error;
  if (!open_log(path, &error)) QMessageBox::warning(this, tr("Open log"), error);
}

void MainWindow::export_plot_dialog(const QString& which) {
  const QString path =
      QFileDialog::getSaveFileName(this, tr("Export the %1 plot (PNG or SVG)").arg(which),
                                   which + QStringLiteral(".png"), tr("Images (*.png *.svg)"));
  if (path.isEmpty()) return;
  QString error;
  if (!plots_->export_plot(which, path, &error)) QMessageBox::warning(this, tr("Export"), error);
}

}  // namespace ts::ui::window
