// The main window's layout: its docks, the first start's geometry and dock sizes, the designer's
// orientation, and the layout, connection and trajectory kept in the settings.
#include "trackstation/ui/window/main_window.hpp"

#include <cmath>

#include <algorithm>

#include <QApplication>
#include <QBoxLayout>
#include <QDockWidget>
#include <QFile>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QScreen>
#include <QScrollArea>
#include <QScrollBar>
#include <QSettings>
#include <QShowEvent>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QVBoxLayout>
#include <QWindow>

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

void MainWindow::build_docks() {
  // Side docks scroll their panel when they are narrower (or shorter) than it needs, so that no panel's
  // texts or plots set the window's minimum size: it fits a 1366x768 screen whatever is shown.
  auto dock = [this](QWidget* content, const QString& title, const QString& name, Qt::DockWidgetArea area) {
    auto* d = new QDockWidget(title, this);
    d->setObjectName(name);
    if (area == Qt::BottomDockWidgetArea) {
      d->setWidget(content);
    } else {
      auto* scroll = new QScrollArea(d);
      scroll->setObjectName(name + QStringLiteral("_scroll"));
      scroll->setWidget(content);
      scroll->setWidgetResizable(true);
      scroll->setFrameShape(QFrame::NoFrame);
      scroll->setMinimumWidth(kDockMinWidth);
      d->setWidget(scroll);
    }
    addDockWidget(area, d);
    return d;
  };
  connection_ = new ConnectionPanel(controller_, this);
  robot_ = new RobotPanel(controller_, this);
  link_ = new LinkHealthPanel(controller_, this);
  gains_ = new GainsPanel(controller_, this);
  run_ = new RunPanel(
      controller_, [this](QString* error) { return run_request(error); }, this);
  events_ = new EventsPanel(this);
  designer_ = new TrajectoryDesigner(this);

  // Left column: connection, robot, link health; right column: run, then the designer and the gains
  // as tabs; the events under the plots (the side columns keep the bottom corners).
  setCorner(Qt::BottomLeftCorner, Qt::LeftDockWidgetArea);
  setCorner(Qt::BottomRightCorner, Qt::RightDockWidgetArea);
  auto* dc = dock(connection_, tr("Connection"), QStringLiteral("dock_connection"), Qt::LeftDockWidgetArea);
  auto* dr = dock(robot_, tr("Robot"), QStringLiteral("dock_robot"), Qt::LeftDockWidgetArea);
  auto* dl = dock(link_, tr("Link health"), QStringLiteral("dock_link"), Qt::LeftDockWidgetArea);
  auto* dn = dock(run_, tr("Run"), QStringLiteral("dock_run"), Qt::RightDockWidgetArea);
  auto* dd = dock(designer_, tr("Trajectory"), QStringLiteral("dock_designer"), Qt::RightDockWidgetArea);
  auto* dg = dock(gains_, tr("Gains"), QStringLiteral("dock_gains"), Qt::RightDockWidgetArea);
  auto* de = dock(events_, tr("Events"), QStringLiteral("dock_events"), Qt::BottomDockWidgetArea);
  connect(dd, &QDockWidget::dockLocationChanged, this, &MainWindow::orient_designer);
  connect(dd, &QDockWidget::topLevelChanged, this, &MainWindow::orient_designer);
  orient_designer();
  splitDockWidget(dc, dr, Qt::Vertical);
  splitDockWidget(dr, dl, Qt::Vertical);
  splitDockWidget(dn, dd, Qt::Vertical);
  tabifyDockWidget(dd, dg);
  dd->raise();
  resizeDocks({de}, {120}, Qt::Vertical);  // the side columns: apply_first_start_layout
}

void MainWindow::orient_designer() {
  // The designer's editor and preview side by side need a wide dock: in a side column they are
  // stacked, at the bottom or floating they sit side by side.
  auto* dd = findChild<QDockWidget*>(QStringLiteral("dock_designer"));
  auto* split = designer_->findChild<QSplitter*>(QStringLiteral("designer_splitter"));
  if (dd == nullptr || split == nullptr) return;
  const Qt::DockWidgetArea area = dockWidgetArea(dd);
  const bool side = !dd->isFloating() && (area == Qt::LeftDockWidgetArea || area == Qt::RightDockWidgetArea);
  split->setOrientation(side ? Qt::Vertical : Qt::Horizontal);
}

QRect first_start_geometry(const QRect& available, const QMargins& frame, const QSize& wanted,
                           const QSize& minimum) {
  const QSize frame_size(frame.left() + frame.right(), frame.top() + frame.bottom());
  const QSize room = (available.size() - frame_size).expandedTo(QSize(0, 0));
  const QSize size = wanted.boundedTo(room).expandedTo(minimum);
  const QSize outer = size + frame_size;
  const QPoint frame_top_left =
      available.topLeft() + QPoint(std::max(0, (available.width() - outer.width()) / 2),
                                   std::max(0, (available.height() - outer.height()) / 2));
  return {frame_top_left + QPoint(frame.left(), frame.top()), size};
}

void MainWindow::place_on_first_start() {
  const QScreen* scr = screen() != nullptr ? screen() : QGuiApplication::primaryScreen();
  if (scr == nullptr) return;
  const QRect avail = scr->availableGeometry();
  // Small screens (up to 1440 px wide) get all of it, larger ones 90 %, unless the caller asks.
  const QSize wanted = options_.first_start_size.isValid()
                           ? options_.first_start_size
                           : (avail.width() <= 1440 ? avail.size() : avail.size() * 9 / 10);
  const QMargins frame = windowHandle() != nullptr ? windowHandle()->frameMargins() : QMargins();
  const QRect client = first_start_geometry(avail, frame, wanted, minimumSizeHint());
  resize(client.size());
  move(client.topLeft() - QPoint(frame.left(), frame.top()));  // a window's position is its frame's
  placed_size_ = client.size();
}

void MainWindow::restore_settings() {
  // First start (or unreadable geometry): most of the screen's available area, never less than the
  // layout needs; the saved geometry is used from then on.
  first_geometry_pending_ = !restoreGeometry(settings_.value(kKeyGeometry).toByteArray());
  if (first_geometry_pending_) place_on_first_start();
  // First start (no saved layout): the docks are sized when the window is first shown, at the
  // size it is shown at (the caller may resize it after construction).
  first_layout_pending_ = !restoreState(settings_.value(kKeyState).toByteArray());
  orient_designer();
  // The designer's editor/preview split as the user left it, when the designer is oriented as it
  // was then (sizes of the other orientation mean nothing); QSplitter scales them to its size.
  if (auto* split = designer_->findChild<QSplitter*>(QStringLiteral("designer_splitter"))) {
    const QVariantList saved = settings_.value(kKeyDesignerSplit).toList();
    const bool vertical = settings_.value(kKeyDesignerSplitVertical).toBool();
    if (!first_layout_pending_ && saved.size() == split->count() &&
        vertical == (split->orientation() == Qt::Vertical)) {
      QList<int> sizes;
      for (const QVariant& v : saved) sizes.push_back(std::max(v.toInt(), 1));
      split->setSizes(sizes);
    }
  }
  ConnectionSpec spec;
  if (settings_.value(kKeyConnectionKind).toString() == QLatin1String("serial")) {
    spec.kind = ConnectionSpec::Kind::kSerial;
    spec.port = settings_.value(kKeyPort).toString();
    spec.baud = settings_.value(kKeyBaud, 115200).toInt();
    spec.auto_reconnect = settings_.value(kKeyAutoReconnect, true).toBool();
  }
  connection_->show_spec(spec);
  connect(connection_, &ConnectionPanel::connected_to, this, [this](const ConnectionSpec& s) {
    settings_.setValue(kKeyConnectionKind, s.kind == ConnectionSpec::Kind::kSerial ? "serial" : "simulated");
    if (s.kind == ConnectionSpec::Kind::kSerial) {
      settings_.setValue(kKeyPort, s.port);
      settings_.setValue(kKeyBaud, s.baud);
      settings_.setValue(kKeyAutoReconnect, s.auto_reconnect);
    }
  });
  const QString last = settings_.value(kKeyTrajectory).toString();
  if (!last.isEmpty() && QFileInfo::exists(last)) {
    QString error;
    if (!designer_->open_file(last, &error)) events_->add(QStringLiteral("info"), error);
  }
}

bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
  if (watched == centralWidget() && event->type() == QEvent::Resize) {
    // Beside the button the mode text needs about 30 characters of room, else it wraps into a tall
    // column that takes the plots' height (a 1280 px window): then it goes under the button.
    const int room_px = centralWidget()->width() - estop_->sizeHint().width() - 24;
    const bool narrow = room_px < 30 * mode_label_->fontMetrics().averageCharWidth();
    const auto direction = narrow ? QBoxLayout::TopToBottom : QBoxLayout::LeftToRight;
    if (bar_->direction() != direction) bar_->setDirection(direction);
  }
  return QMainWindow::eventFilter(watched, event);
}

void MainWindow::showEvent(QShowEvent* event) {
  QMainWindow::showEvent(event);
  if (first_geometry_pending_) {
    first_geometry_pending_ = false;
    // The platform window exists now, and with it (on most platforms) the frame's margins: placed
    // again with them, unless the owner has sized the window itself since.
    const QScreen* scr = screen();
    if (size() == placed_size_ && scr != nullptr && !scr->availableGeometry().contains(frameGeometry()))
      place_on_first_start();
  }
  if (first_layout_pending_) {
    first_layout_pending_ = false;
    apply_first_start_layout();
  }
}

void MainWindow::apply_first_start_layout() {
  // The side columns as wide as their widest panel needs without scrolling sideways (at least 300
  // px on the left, 480 on the right, where the designer's form is), within a quarter (left) and 38 % (right)
  // of the window, so the plots keep the middle on a 1280 px screen too. In each column the small panels get
  // the height they ask for, the connection list and the designer the rest.
  const auto scroll_of = [this](const char* dock) {
    return findChild<QScrollArea*>(QLatin1String(dock) + QStringLiteral("_scroll"));
  };
  const auto wants_w = [&](std::initializer_list<const char*> docks, int at_least) {
    int w = at_least;
    for (const char* name : docks) {
      if (const QScrollArea* scroll = scroll_of(name))
        w = std::max(
            w, scroll->widget()->minimumSizeHint().width() + scroll->verticalScrollBar()->sizeHint().width());
    }
    return w;
  };
  // The height a dock's panel asks for at the column's width (a wrapping label's lines too), its
  // title, and `lines` more lines of text (a message that appears later).
  const auto wants_h = [&](const char* name, int width_px, int lines) {
    auto* d = findChild<QDockWidget*>(QLatin1String(name));
    const QScrollArea* scroll = scroll_of(name);
    if (d == nullptr || scroll == nullptr) return 0;
    const QWidget* content = scroll->widget();
    const int title = std::max(d->minimumSizeHint().height() - scroll->minimumSizeHint().height(), 0);
    const int h =
        content->hasHeightForWidth() ? content->heightForWidth(width_px) : content->sizeHint().height();
    return std::max(h, content->minimumSizeHint().height()) + title + lines * fontMetrics().lineSpacing() + 4;
  };
  auto* dc = findChild<QDockWidget*>(QStringLiteral("dock_connection"));
  auto* dr = findChild<QDockWidget*>(QStringLiteral("dock_robot"));
  auto* dl = findChild<QDockWidget*>(QStringLiteral("dock_link"));
  auto* dn = findChild<QDockWidget*>(QStringLiteral("dock_run"));
  auto* dd = findChild<QDockWidget*>(QStringLiteral("dock_designer"));
  if (dc == nullptr || dr == nullptr || dl == nullptr || dn == nullptr || dd == nullptr) return;
  const int left_w = std::min(wants_w({"dock_connection", "dock_robot", "dock_link"}, 300), width() / 4);
  const int right_w = std::min(wants_w({"dock_run", "dock_designer", "dock_gains"}, 480), width() * 38 / 100);
  resizeDocks({dc, dn}, {left_w, right_w}, Qt::Horizontal);
  const int robot_h = wants_h("dock_robot", left_w, 0), link_h = wants_h("dock_link", left_w, 0);
  const int column_h = height() - menuBar()->sizeHint().height() - statusBar()->sizeHint().height();
  resizeDocks({dc, dr, dl},
              {std::max(column_h - robot_h - link_h, dc->minimumSizeHint().height()), robot_h, link_h},
              Qt::Vertical);
  const int run_h = std::min(wants_h("dock_run", right_w, 1), column_h * 3 / 10);
  resizeDocks({dn, dd}, {run_h, std::max(column_h - run_h, dd->minimumSizeHint().height())}, Qt::Vertical);
}

void MainWindow::save_settings() {
  settings_.setValue(kKeyGeometry, saveGeometry());
  settings_.setValue(kKeyState, saveState());
  if (const auto* split = designer_->findChild<QSplitter*>(QStringLiteral("designer_splitter"))) {
    QVariantList sizes;
    for (int size : split->sizes()) sizes.push_back(size);
    settings_.setValue(kKeyDesignerSplit, sizes);
    settings_.setValue(kKeyDesignerSplitVertical, split->orientation() == Qt::Vertical);
  }
  if (!designer_->file_path().isEmpty()) settings_.setValue(kKeyTrajectory, designer_->file_path());
  settings_.sync();
}

}  // namespace ts::ui::window
