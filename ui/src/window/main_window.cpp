#include "trackstation/ui/window/main_window.hpp"

#include <cmath>

#include <QAbstractSpinBox>
#include <algorithm>

#include <QApplication>
#include <QBoxLayout>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QKeySequenceEdit>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QScreen>
#include <QScrollArea>
#include <QScrollBar>
#include <QSettings>
#include <QShowEvent>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTextEdit>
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

namespace ts::ui::window {

namespace {

constexpr int kDockMinWidth = 220;  // px: a side dock narrower than its panel scrolls it
constexpr const char* kKeyGeometry = "window/geometry";
constexpr const char* kKeyState = "window/state";
constexpr const char* kKeyDesignerSplit = "window/designer_split";  // editor, preview [px]
constexpr const char* kKeyDesignerSplitVertical = "window/designer_split_vertical";
constexpr const char* kKeyConnectionKind = "connection/kind";
constexpr const char* kKeyPort = "connection/port";
constexpr const char* kKeyBaud = "connection/baud";
constexpr const char* kKeyAutoReconnect = "connection/auto_reconnect";
constexpr const char* kKeyTrajectory = "trajectory/last_file";
constexpr const char* kKeyLogDir = "logs/dir";
constexpr const char* kKeyOpenLog = "logs/open_log";  // set while a run log is being written

/// True for widgets where Space types a character.
bool is_text_editor(const QWidget* w) {
  for (; w != nullptr; w = w->parentWidget()) {
    if (qobject_cast<const QLineEdit*>(w) || qobject_cast<const QTextEdit*>(w) ||
        qobject_cast<const QPlainTextEdit*>(w) || qobject_cast<const QAbstractSpinBox*>(w) ||
        qobject_cast<const QKeySequenceEdit*>(w))
      return true;
    if (w->isWindow()) break;
  }
  return false;
}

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

// ---------------------------------------------------------------------------------------------
// The emergency stop's keyboard path: an application-wide event filter, so it works whatever has
// focus (docks, plots, the designer's editors, a dialog). Esc always; Space unless a text editor has
// the focus. The key is consumed (so it triggers once and never also clicks a focused button),
// except Esc in a modal dialog, which still closes the dialog.

class EmergencyStopFilter : public QObject {
 public:
  explicit EmergencyStopFilter(std::function<void()> action) : action_(std::move(action)) {}

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override {
    if (event->type() != QEvent::KeyPress) return false;
    auto* key = static_cast<QKeyEvent*>(event);
    if (key->isAutoRepeat() || key->modifiers() != Qt::NoModifier) return false;
    const bool esc = key->key() == Qt::Key_Escape;
    const bool space = key->key() == Qt::Key_Space;
    if (!esc && !space) return false;
    auto* widget = qobject_cast<QWidget*>(watched);
    if (widget == nullptr) return false;
    if (space && is_text_editor(QApplication::focusWidget())) return false;
    action_();
    // Esc in another window (a dialog) still closes it; everywhere else the key is the stop's.
    const QWidget* window = widget->window();
    const bool in_dialog = window != nullptr && window->isModal();
    return !(esc && in_dialog);
  }

 private:
  std::function<void()> action_;
};

// ---------------------------------------------------------------------------------------------
// Banner

Banner::Banner(QWidget* parent) : QWidget(parent) {
  setAutoFillBackground(true);
  QPalette pal = palette();
  // A warm tint of the desktop's own window colour (readable in light and dark themes).
  const QColor base = pal.color(QPalette::Window);
  const QColor tint(0xd6, 0x9e, 0x2e);
  pal.setColor(QPalette::Window,
               QColor((base.red() * 3 + tint.red()) / 4, (base.green() * 3 + tint.green()) / 4,
                      (base.blue() * 3 + tint.blue()) / 4));
  setPalette(pal);
  auto* h = new QHBoxLayout(this);
  h->setContentsMargins(10, 6, 10, 6);
  label_ = new QLabel(this);
  label_->setWordWrap(true);
  label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  h->addWidget(label_, 1);
  hide();
}

void Banner::show_message(const QString& text,
                          const std::vector<std::pair<QString, std::function<void()>>>& actions) {
  for (QPushButton* b : buttons_) b->deleteLater();
  buttons_.clear();
  label_->setText(text);
  for (const auto& [name, action] : actions) {
    auto* b = new QPushButton(name, this);
    connect(b, &QPushButton::clicked, this, action);
    layout()->addWidget(b);
    buttons_.push_back(b);
  }
  show();
}

void Banner::dismiss() {
  hide();
}
QString Banner::text() const {
  return label_->text();
}
QPushButton* Banner::action_button(int index) const {
  return index >= 0 && index < static_cast<int>(buttons_.size()) ? buttons_[static_cast<std::size_t>(index)]
                                                                 : nullptr;
}

// ---------------------------------------------------------------------------------------------
// MainWindow

MainWindow::MainWindow(const WindowOptions& options, QWidget* parent)
    : QMainWindow(parent), settings_(*options.settings), options_(options) {
  setWindowTitle(QStringLiteral("TrackStation"));
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowTabbedDocks | QMainWindow::AllowNestedDocks);
  QString log_dir = options.log_dir;
  if (log_dir.isEmpty()) log_dir = settings_.value(kKeyLogDir).toString();
  if (log_dir.isEmpty())
    log_dir = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + QStringLiteral("/logs");
  controller_.set_log_dir(log_dir);
  controller_.set_simulated_options(options.simulated);

  // Central: banners, the emergency-stop bar, the plots, the replay timeline.
  auto* central = new QWidget(this);
  auto* v = new QVBoxLayout(central);
  v->setContentsMargins(4, 4, 4, 4);
  v->setSpacing(4);
  device_banner_ = new Banner(central);
  crash_banner_ = new Banner(central);
  replay_banner_ = new Banner(central);
  v->addWidget(device_banner_);
  v->addWidget(crash_banner_);
  v->addWidget(replay_banner_);
  bar_ = new QBoxLayout(QBoxLayout::LeftToRight);
  auto* bar = bar_;
  estop_ = new QPushButton(tr("EMERGENCY STOP  (Esc / Space)"), central);
  estop_->setObjectName(QStringLiteral("emergency_stop"));
  estop_->setMinimumHeight(40);
  estop_->setFocusPolicy(Qt::NoFocus);  // Space and Esc are the filter's, never "click the focused button"
  estop_->setStyleSheet(
      QStringLiteral("QPushButton { background: #c53030; color: white; font-weight: bold; font-size: 14pt;"
                     " border-radius: 6px; padding: 4px 18px; }"
                     "QPushButton:pressed { background: #9b2c2c; }"));
  estop_->setToolTip(tr("Stops the robot at once. Esc whatever has focus; Space unless typing in a field"));
  mode_label_ = new QLabel(central);
  mode_label_->setObjectName(QStringLiteral("mode_label"));
  QFont f = mode_label_->font();
  f.setPointSizeF(f.pointSizeF() * 1.15);
  mode_label_->setFont(f);
  mode_label_->setWordWrap(true);  // a long mode text wraps rather than widening the window
  bar->addWidget(estop_);
  bar->addSpacing(12);
  bar->addWidget(mode_label_, 1);
  v->addLayout(bar);
  central->installEventFilter(this);  // the bar's direction follows the central width
  plots_ = new LivePlots(central);
  v->addWidget(plots_, 1);
  timeline_ = new ReplayTimeline(central);
  timeline_->hide();
  v->addWidget(timeline_);
  setCentralWidget(central);
  connect(estop_, &QPushButton::clicked, this, &MainWindow::emergency_stop);

  build_docks();
  build_menus();
  statusBar()->showMessage(tr("Ready"));

  estop_filter_ = std::make_unique<EmergencyStopFilter>([this] { emergency_stop(); });
  qApp->installEventFilter(estop_filter_.get());

  // Controller -> window.
  connect(&controller_, &StationController::event, events_, &EventsPanel::add);
  connect(&controller_, &StationController::telemetry, this, [this](const link::TelemetrySample& s) {
    last_t_s_ = s.t_ms / 1000.0;
    if (!replay_) plots_->append(s);
  });
  connect(&controller_, &StationController::run_starting, this, [this](const core::Trajectory& t) {
    if (replay_) close_replay();
    live_events_.clear();
    last_t_s_ = 0;
    plots_->clear();
    plots_->set_reference(t);
    plots_->set_follow(true);
    plots_->set_cursor_time(std::nan(""));
    add_plot_event(tr("start"));
  });
  connect(&controller_, &StationController::run_state_changed, this, &MainWindow::on_run_state);
  connect(
      &controller_, &StationController::run_ended, this,
      [this](bool ok, const QString& reason, const QString& path) {
        add_plot_event(ok ? tr("finished") : tr("ended"));
        statusBar()->showMessage(ok ? tr("Run finished; log %1").arg(path) : tr("Run ended: %1").arg(reason));
        emit run_ended(ok, reason, path);
      });
  connect(&controller_, &StationController::device_lost, this, [this](const QString& why) {
    device_banner_->show_message(
        tr("<b>The serial device %1 vanished</b> (%2). Waiting for the same device to come "
           "back; the robot stops by itself after its heartbeat timeout.")
            .arg(controller_.connection().port, why.toHtmlEscaped()));
  });
  connect(&controller_, &StationController::device_back, this, [this](const QString& what) {
    device_banner_->dismiss();
    statusBar()->showMessage(tr("Reconnected to %1").arg(what), 5000);
  });
  connect(&controller_, &StationController::connection_changed, this, [this](bool connected) {
    if (!connected) device_banner_->dismiss();
    update_title();
  });
  connect(&controller_, &StationController::log_opened, this, [this](const QString& path) {
    settings_.setValue(kKeyOpenLog, path);
    settings_.sync();
  });
  connect(&controller_, &StationController::log_closed, this, [this](const QString& path) {
    if (settings_.value(kKeyOpenLog).toString() == path) settings_.remove(kKeyOpenLog);
    settings_.sync();
  });

  // The designer -> gains design, plots' reference.
  connect(designer_, &TrajectoryDesigner::trajectory_changed, this, &MainWindow::on_trajectory_changed);
  connect(designer_, &TrajectoryDesigner::file_path_changed, this, [this](const QString& path) {
    if (!path.isEmpty()) settings_.setValue(kKeyTrajectory, path);
    run_->set_trajectory_name(trajectory_run_name());
    update_title();
  });
  connect(designer_, &TrajectoryDesigner::modified_changed, this, [this] { update_title(); });

  // The timeline drives the replay.
  connect(timeline_, &ReplayTimeline::seek_requested, this, [this](double t) {
    if (replay_) replay_->seek(t);
  });
  connect(timeline_, &ReplayTimeline::play_pause_requested, this, [this](bool play) {
    if (!replay_) return;
    if (play) {
      if (replay_->position_s() >= replay_->duration_s()) replay_->seek(0);
      replay_->play();
    } else {
      replay_->pause();
    }
  });
  connect(timeline_, &ReplayTimeline::speed_changed, this, [this](double speed) {
    if (replay_) replay_->set_speed(speed);
  });
  connect(timeline_, &ReplayTimeline::step_requested, this, [this] {
    if (replay_) replay_->step();
  });

  restore_settings();
  on_trajectory_changed();
  if (options.offer_crash_log) check_crash_log();
  update_title();
}

MainWindow::~MainWindow() {
  qApp->removeEventFilter(estop_filter_.get());
  if (centralWidget() != nullptr) centralWidget()->removeEventFilter(this);
  // The children outlive this destructor (QWidget deletes them after it): the designer's undo stack
  // still emits modified_changed while it is torn down, and its slots here would run on a half-destroyed
  // window (UBSan: member call on a QWidget that is no longer a MainWindow). Cut those connections first.
  if (designer_) QObject::disconnect(designer_, nullptr, this, nullptr);
  if (timeline_) QObject::disconnect(timeline_, nullptr, this, nullptr);
  replay_.reset();
}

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

bool MainWindow::connect_last() {
  return connection_->connect_chosen();
}

bool MainWindow::load_trajectory(const QString& path, QString* error) {
  if (!designer_->open_file(path, error)) return false;
  settings_.setValue(kKeyTrajectory, designer_->file_path());
  return true;
}

bool MainWindow::start_run() {
  return run_->start();
}

void MainWindow::emergency_stop() {
  controller_.emergency_stop();
  add_plot_event(tr("E-STOP"));
  statusBar()->showMessage(tr("EMERGENCY STOP sent"));
}

std::optional<RunRequest> MainWindow::run_request(QString* error) const {
  if (!designer_->is_valid()) {
    if (error)
      *error = tr("the trajectory editor holds invalid input: %1").arg(designer_->validation_message());
    return std::nullopt;
  }
  RunRequest r;
  r.trajectory = designer_->trajectory();
  if (r.trajectory.samples.empty()) {
    if (error) *error = tr("the trajectory has no samples");
    return std::nullopt;
  }
  const auto choice = gains_->controller_choice(error);
  if (!choice) return std::nullopt;
  r.gains = choice->gains;
  r.controller = choice->name;
  r.controller_parameters = choice->parameters;
  r.name = trajectory_run_name();
  r.source_file = designer_->file_path();
  r.source_text = QString::fromStdString(designer_->trajectory_json());
  r.profile = designer_->robot_profile();
  return r;
}

QString MainWindow::trajectory_run_name() const {
  if (!designer_->file_path().isEmpty()) return QFileInfo(designer_->file_path()).completeBaseName();
  return designer_->trajectory_name();
}

void MainWindow::on_trajectory_changed() {
  const core::Trajectory t = designer_->trajectory();
  run_->set_trajectory(trajectory_run_name(), t.samples.size());
  gains_->set_trajectory(t);
  gains_->set_limits(designer_->robot_profile().limits);
  // The plots preview the new reference unless they show a run (live, ended, or replayed).
  const RunState s = controller_.run_state();
  if (!replay_ && (s == RunState::kNone || s == RunState::kUploading || s == RunState::kReady)) {
    plots_->clear();
    plots_->set_reference(t);
  }
  // The simulated robot stands where the next connection's run starts.
  SimulatedRobotOptions sim = controller_.simulated_options();
  if (!t.samples.empty()) sim.initial_pose = t.robot_initial.value_or(t.samples.front().pose());
  sim.profile = designer_->robot_profile();
  controller_.set_simulated_options(sim);
  update_title();
}

void MainWindow::on_run_state(RunState state, const QString& detail) {
  (void)detail;
  update_title();
  if (state == RunState::kFailed && controller_.session() != nullptr) {
    const auto robot = controller_.session()->robot_state();
    if (robot && *robot == link::RobotState::kAborted) add_plot_event(tr("aborted"));
  }
}

double MainWindow::last_sample_t_s() const {
  return last_t_s_;
}

void MainWindow::add_plot_event(const QString& label) {
  if (replay_) return;
  const RunState s = controller_.run_state();
  if (s == RunState::kNone || s == RunState::kUploading || s == RunState::kReady) {
    if (label != tr("start")) return;
  }
  live_events_.emplace_back(last_sample_t_s(), label);
  plots_->set_events(live_events_);
}

void MainWindow::update_title() {
  QString name = designer_->trajectory_name();
  if (!designer_->file_path().isEmpty()) name = QFileInfo(designer_->file_path()).fileName();
  if (designer_->is_modified()) name += QLatin1Char('*');
  setWindowTitle(QStringLiteral("%1 - TrackStation").arg(name));
  QString mode;
  if (replay_) {
    mode = tr("Replay: %1").arg(QFileInfo(timeline_->property("log_path").toString()).fileName());
  } else if (controller_.is_connected()) {
    mode = tr("Live: %1  |  run: %2")
               .arg(controller_.connection().text(), QLatin1String(to_string(controller_.run_state())));
  } else {
    mode = tr("Not connected");
  }
  mode_label_->setText(mode);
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

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!designer_->maybe_save()) {
    event->ignore();
    return;
  }
  const RunState s = controller_.run_state();
  if (s == RunState::kRunning || s == RunState::kStarting) {
    const auto answer =
        QMessageBox::question(this, tr("A run is under way"), tr("The robot is running. Stop it and quit?"));
    if (answer != QMessageBox::Yes) {
      event->ignore();
      return;
    }
    controller_.stop();
  }
  save_settings();
  controller_.disconnect_from();
  event->accept();
}

}  // namespace ts::ui::window
