#include "trackstation/ui/window/run_panel.hpp"

#include <algorithm>
#include <tuple>

#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
#include <QProgressBar>
#include <QPushButton>
#include <QVBoxLayout>

namespace ts::ui::window {

RunPanel::RunPanel(StationController& controller, RequestProvider provider, QWidget* parent)
    : QWidget(parent), controller_(controller), provider_(std::move(provider)) {
  auto* v = new QVBoxLayout(this);
  auto* buttons = new QHBoxLayout;
  upload_ = new QPushButton(tr("&Upload"), this);
  start_ = new QPushButton(tr("&Start"), this);
  stop_ = new QPushButton(tr("S&top"), this);
  upload_->setToolTip(tr("Handshake, parameters with read-back, upload with hash check (Ctrl+U)"));
  start_->setToolTip(tr("Start the uploaded trajectory; uploads it first when needed (Ctrl+R)"));
  stop_->setToolTip(tr("Stop the run: the robot ramps to rest (Ctrl+.)"));
  upload_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_U));
  start_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
  stop_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Period));
  buttons->addWidget(upload_);
  buttons->addWidget(start_);
  buttons->addWidget(stop_);
  v->addLayout(buttons);
  progress_ = new QProgressBar(this);
  progress_->setObjectName(QStringLiteral("upload_progress"));
  progress_->setRange(0, 1);
  progress_->setValue(0);
  v->addWidget(progress_);
  auto* form = new QFormLayout;
  state_ = new QLabel(tr("no run"), this);
  hash_ = new QLabel(QStringLiteral("-"), this);
  hash_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  form->addRow(tr("Run"), state_);
  form->addRow(tr("Verified hash"), hash_);
  v->addLayout(form);
  message_label_ = new QLabel(this);
  message_label_->setWordWrap(true);
  message_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  v->addWidget(message_label_);
  v->addStretch(1);

  connect(upload_, &QPushButton::clicked, this, [this] { upload(); });
  connect(start_, &QPushButton::clicked, this, [this] { start(); });
  connect(stop_, &QPushButton::clicked, this, [this] { stop(); });
  connect(&controller_, &StationController::upload_progress, this, [this](int acked, int total) {
    acked_ = acked;
    total_ = total;
    update_bar();
  });
  connect(&controller_, &StationController::upload_verified, this, [this](std::uint32_t hash) {
    hash_->setText(QStringLiteral("0x%1 (robot's equal)").arg(hash, 8, 16, QLatin1Char('0')));
    verified_ = true;
    update_bar();
  });
  connect(&controller_, &StationController::run_state_changed, this,
          [this](RunState state, const QString& detail) {
            state_->setText(QLatin1String(to_string(state)));
            if (state == RunState::kUploading && detail.startsWith(QLatin1String("opening"))) {
              hash_->setText(QStringLiteral("-"));
              acked_ = 0;
              verified_ = false;
            }
            if (!detail.isEmpty()) set_message(detail, state == RunState::kFailed);
            if (state == RunState::kReady && start_when_ready_) {
              // Queued: run_state_changed is emitted inside the procedure's own signal.
              QMetaObject::invokeMethod(
                  this,
                  [this] {
                    if (start_when_ready_ && controller_.run_state() == RunState::kReady) start();
                  },
                  Qt::QueuedConnection);
            }
            if (state == RunState::kFailed || state == RunState::kNone) start_when_ready_ = false;
            update_buttons();
            update_bar();
          });
  connect(&controller_, &StationController::connection_changed, this, [this](bool connected) {
    if (!connected) uploaded_revision_.reset();  // another robot, or this one restarted, may hold nothing
    update_buttons();
    update_bar();
  });
  update_buttons();
  update_bar();
}

void RunPanel::set_trajectory(const QString& name, std::size_t samples) {
  name_ = name;
  samples_ = samples;
  ++revision_;
  update_bar();
}

void RunPanel::set_trajectory_name(const QString& name) {
  name_ = name;
  update_bar();
}

QString RunPanel::progress_text() const {
  return progress_->text();
}

void RunPanel::update_bar() {
  // QProgressBar's format replaces %p, %v and %m; a '%' of the name is kept from forming one by a
  // word joiner after it.
  QString name = name_;
  name.replace(QLatin1Char('%'), QStringLiteral("%\u2060"));
  const QString samples = QLocale().toString(static_cast<qulonglong>(samples_));
  const bool this_one = uploaded_revision_ && *uploaded_revision_ == revision_;
  int value = 0, maximum = 1;
  QString text;
  if (!this_one) {
    text = samples_ == 0 ? tr("no trajectory loaded") : tr("%1: %2 samples, not uploaded").arg(name, samples);
  } else if (verified_) {
    text = tr("%1: %2 samples uploaded, hash verified").arg(name, samples);
    value = maximum = 1;
  } else {
    maximum = std::max(total_, 1);
    value = std::min(acked_, maximum);
    const QString progress = tr("%1 / %2 chunks").arg(QLocale().toString(acked_), QLocale().toString(total_));
    text = controller_.run_state() == RunState::kFailed
               ? tr("%1: not uploaded (stopped at %2)").arg(name, progress)
               : tr("%1: upload %2").arg(name, progress);
  }
  progress_->setRange(0, maximum);
  progress_->setValue(value);
  progress_->setFormat(text);
}

QString RunPanel::hash_text() const {
  return hash_->text();
}

bool RunPanel::upload() {
  QString error;
  const auto request = provider_(&error);
  if (!request) {
    set_message(tr("Upload refused: %1").arg(error), true);
    return false;
  }
  // What the bar reports from here on: this revision, nothing acknowledged yet of its samples (one
  // chunk each).
  const auto previous = std::make_tuple(uploaded_revision_, acked_, total_, verified_);
  uploaded_revision_ = revision_;
  acked_ = 0;
  total_ = static_cast<int>(request->trajectory.samples.size());
  verified_ = false;
  if (!controller_.upload(*request, &error)) {
    std::tie(uploaded_revision_, acked_, total_, verified_) = previous;
    update_bar();
    set_message(tr("Upload refused: %1").arg(error), true);
    return false;
  }
  update_bar();
  return true;
}

bool RunPanel::start() {
  QString error;
  if (controller_.run_state() != RunState::kReady) {
    // Nothing verified on the robot yet: upload first, start once it is verified.
    if (controller_.run_state() == RunState::kUploading) {
      start_when_ready_ = true;
      return true;
    }
    if (!upload()) return false;
    start_when_ready_ = true;
    return true;
  }
  start_when_ready_ = false;
  if (!controller_.start(&error)) {
    set_message(tr("Start refused: %1").arg(error), true);
    return false;
  }
  return true;
}

void RunPanel::stop() {
  controller_.stop();
}

void RunPanel::set_message(const QString& text, bool error) {
  message_ = text;
  message_label_->setText(text);
  message_label_->setStyleSheet(error ? QStringLiteral("color: #c53030;") : QString());
}

void RunPanel::update_buttons() {
  const bool connected = controller_.is_connected();
  const RunState s = controller_.run_state();
  const bool active = s == RunState::kStarting || s == RunState::kRunning;
  upload_->setEnabled(connected && !active);
  start_->setEnabled(connected && !active);
  stop_->setEnabled(connected);
}

}  // namespace ts::ui::window
