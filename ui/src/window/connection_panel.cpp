#include "trackstation/ui/window/connection_panel.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSerialPortInfo>
#include <QTreeWidget>
#include <QVBoxLayout>

namespace ts::ui::window {

namespace {

constexpr int kRoleSimulated = Qt::UserRole + 1;
constexpr int kRolePath = Qt::UserRole + 2;

QString hex4(quint16 v) {
  return QStringLiteral("%1").arg(v, 4, 16, QLatin1Char('0'));
}

/// Every cell's tooltip is the whole row (the left column is narrower than the four columns).
void set_row_tooltip(QTreeWidgetItem* item) {
  QStringList parts;
  for (int c = 0; c < item->columnCount(); ++c)
    if (!item->text(c).isEmpty()) parts << item->text(c);
  for (int c = 0; c < item->columnCount(); ++c) item->setToolTip(c, parts.join(QStringLiteral(" \u2014 ")));
}

/// VID:PID and Serial only when some port has them (none for a built-in UART or a pty): the device
/// and its description then share the narrow column without a sideways scroll bar.
void hide_empty_columns(QTreeWidget& ports) {
  for (int c = 2; c < ports.columnCount(); ++c) {
    bool any = false;
    for (int i = 0; i < ports.topLevelItemCount() && !any; ++i)
      any = !ports.topLevelItem(i)->text(c).isEmpty();
    ports.setColumnHidden(c, !any);
  }
}

QString usb_text(const QSerialPortInfo& p) {
  if (!p.hasVendorIdentifier()) return QString();
  QString t = hex4(p.vendorIdentifier());
  if (p.hasProductIdentifier()) t += QLatin1Char(':') + hex4(p.productIdentifier());
  return t;
}

}  // namespace

ConnectionPanel::ConnectionPanel(StationController& controller, QWidget* parent)
    : QWidget(parent), controller_(controller) {
  auto* v = new QVBoxLayout(this);
  ports_ = new QTreeWidget(this);
  ports_->setObjectName(QStringLiteral("connection_ports"));
  ports_->setColumnCount(4);
  ports_->setHeaderLabels({tr("Device"), tr("Description"), tr("VID:PID"), tr("Serial")});
  ports_->setRootIsDecorated(false);
  ports_->setUniformRowHeights(true);
  ports_->header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  ports_->header()->setStretchLastSection(true);
  ports_->setMinimumHeight(60);
  // As tall as its rows want (not a fixed 192 px): the dock's share of the column decides the rest.
  ports_->setSizeAdjustPolicy(QAbstractScrollArea::AdjustToContents);
  v->addWidget(ports_, 1);

  auto* form = new QFormLayout;
  path_ = new QLineEdit(this);
  path_->setPlaceholderText(tr("/dev/ttyACM0 or a pty path"));
  path_->setClearButtonEnabled(true);
  form->addRow(tr("Device"), path_);
  baud_ = new QComboBox(this);
  baud_->setEditable(true);
  for (const char* b : {"9600", "57600", "115200", "230400", "460800", "921600", "1000000"})
    baud_->addItem(QLatin1String(b));
  baud_->setCurrentText(QStringLiteral("115200"));
  form->addRow(tr("Baud"), baud_);
  // A short label keeps the left column narrow (the window fits 1366 px); the tooltip says it all.
  auto_reconnect_ = new QCheckBox(tr("Reconnect automatically"), this);
  auto_reconnect_->setToolTip(tr("Reconnect to the same device when it comes back"));
  auto_reconnect_->setChecked(true);
  form->addRow(QString(), auto_reconnect_);
  v->addLayout(form);

  auto* buttons = new QHBoxLayout;
  connect_ = new QPushButton(tr("&Connect"), this);
  disconnect_ = new QPushButton(tr("&Disconnect"), this);
  buttons->addWidget(connect_);
  buttons->addWidget(disconnect_);
  v->addLayout(buttons);
  status_ = new QLabel(this);
  status_->setWordWrap(true);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  v->addWidget(status_);

  // The built-in simulated robot, always first.
  auto* sim = new QTreeWidgetItem(
      {tr("Simulated robot"), tr("firmware and robot plant in-process"), QString(), QString()});
  sim->setData(0, kRoleSimulated, true);
  set_row_tooltip(sim);
  ports_->addTopLevelItem(sim);
  ports_->setCurrentItem(sim);
  hide_empty_columns(*ports_);

  connect(ports_, &QTreeWidget::currentItemChanged, this, [this] { on_selection(); });
  connect(ports_, &QTreeWidget::itemDoubleClicked, this, [this] { connect_chosen(); });
  connect(connect_, &QPushButton::clicked, this, [this] { connect_chosen(); });
  connect(disconnect_, &QPushButton::clicked, this, [this] { controller_.disconnect_from(); });
  connect(&controller_, &StationController::connection_changed, this,
          [this](bool connected, const QString& what) {
            set_message(connected ? tr("Connected: %1").arg(what) : tr("Not connected"), false);
            update_buttons();
          });
  connect(&controller_, &StationController::device_lost, this, [this](const QString& why) {
    set_message(tr("Device lost (%1); waiting for it to come back").arg(why), true);
  });
  connect(&controller_, &StationController::device_back, this,
          [this](const QString& what) { set_message(tr("Reconnected: %1").arg(what), false); });
  poll_.setInterval(1000);
  poll_.callOnTimeout(this, &ConnectionPanel::refresh_ports);
  poll_.start();
  refresh_ports();
  on_selection();
  set_message(tr("Not connected"), false);
  update_buttons();
}

void ConnectionPanel::refresh_ports() {
  const auto infos = QSerialPortInfo::availablePorts();
  QStringList ids;
  for (const auto& p : infos)
    ids << p.systemLocation() + QLatin1Char('|') + usb_text(p) + QLatin1Char('|') + p.serialNumber();
  if (ids == listed_) return;
  listed_ = ids;
  const QTreeWidgetItem* current = ports_->currentItem();
  const QString selected = current ? current->data(0, kRolePath).toString() : QString();
  while (ports_->topLevelItemCount() > 1) delete ports_->takeTopLevelItem(1);
  for (const auto& p : infos) {
    QString description = p.description();
    if (!p.manufacturer().isEmpty() && !description.contains(p.manufacturer()))
      description += QStringLiteral(" (%1)").arg(p.manufacturer());
    auto* item = new QTreeWidgetItem({p.systemLocation(), description, usb_text(p), p.serialNumber()});
    item->setData(0, kRolePath, p.systemLocation());
    set_row_tooltip(item);
    ports_->addTopLevelItem(item);
    if (!selected.isEmpty() && p.systemLocation() == selected) ports_->setCurrentItem(item);
  }
  hide_empty_columns(*ports_);
}

int ConnectionPanel::port_count() const {
  return ports_->topLevelItemCount() - 1;
}

void ConnectionPanel::on_selection() {
  const QTreeWidgetItem* item = ports_->currentItem();
  const bool simulated = item != nullptr && item->data(0, kRoleSimulated).toBool();
  if (item != nullptr && !simulated) path_->setText(item->data(0, kRolePath).toString());
  path_->setEnabled(!simulated);
  baud_->setEnabled(!simulated);
  auto_reconnect_->setEnabled(!simulated);
}

std::optional<ConnectionSpec> ConnectionPanel::chosen(QString* error) const {
  ConnectionSpec spec;
  const QTreeWidgetItem* item = ports_->currentItem();
  if (item != nullptr && item->data(0, kRoleSimulated).toBool()) return spec;
  spec.kind = ConnectionSpec::Kind::kSerial;
  spec.port = path_->text().trimmed();
  if (spec.port.isEmpty()) {
    if (error) *error = tr("Device: choose a serial port or type its path");
    return std::nullopt;
  }
  bool ok = false;
  const int baud = baud_->currentText().trimmed().toInt(&ok);
  if (!ok || baud <= 0) {
    if (error) *error = tr("Baud: expected a positive whole number, got '%1'").arg(baud_->currentText());
    return std::nullopt;
  }
  spec.baud = baud;
  spec.auto_reconnect = auto_reconnect_->isChecked();
  return spec;
}

void ConnectionPanel::show_spec(const ConnectionSpec& spec) {
  if (spec.kind == ConnectionSpec::Kind::kSimulated) {
    ports_->setCurrentItem(ports_->topLevelItem(0));
  } else {
    QTreeWidgetItem* match = nullptr;
    for (int i = 1; i < ports_->topLevelItemCount(); ++i)
      if (ports_->topLevelItem(i)->data(0, kRolePath).toString() == spec.port)
        match = ports_->topLevelItem(i);
    if (match != nullptr) {
      ports_->setCurrentItem(match);
    } else {
      ports_->setCurrentItem(nullptr);
      ports_->clearSelection();
    }
    path_->setText(spec.port);
    baud_->setCurrentText(QString::number(spec.baud));
    auto_reconnect_->setChecked(spec.auto_reconnect);
    path_->setEnabled(true);
    baud_->setEnabled(true);
    auto_reconnect_->setEnabled(true);
  }
}

bool ConnectionPanel::connect_chosen() {
  QString error;
  const auto spec = chosen(&error);
  if (!spec) {
    set_message(error, true);
    return false;
  }
  if (!controller_.connect_to(*spec, &error)) {
    set_message(error, true);
    update_buttons();
    return false;
  }
  emit connected_to(*spec);
  return true;
}

void ConnectionPanel::set_message(const QString& text, bool error) {
  message_ = text;
  status_->setText(text);
  status_->setStyleSheet(error ? QStringLiteral("color: #c53030;") : QString());
}

void ConnectionPanel::update_buttons() {
  disconnect_->setEnabled(controller_.is_connected());
  connect_->setText(controller_.is_connected() ? tr("Re&connect") : tr("&Connect"));
}

}  // namespace ts::ui::window
