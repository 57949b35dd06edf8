#include "trackstation/link/station/serial_transport.hpp"

#include <QFileInfo>
#include <QSerialPort>

namespace ts::link::station {
namespace {

/// "ttyACM0" -> "/dev/ttyACM0"; paths are kept.
QString location_of(const QString& port) {
  return port.contains('/') ? port : QStringLiteral("/dev/") + port;
}

/// The device node a path leads to (symlinks resolved), empty if it does not exist.
QString resolve(const QString& path) {
  return QFileInfo(path).canonicalFilePath();
}

std::optional<QSerialPortInfo> port_info_at(const QString& system_location) {
  if (system_location.isEmpty()) return std::nullopt;
  for (const QSerialPortInfo& info : QSerialPortInfo::availablePorts()) {
    if (info.systemLocation() == system_location || resolve(info.systemLocation()) == system_location)
      return info;
  }
  return std::nullopt;
}

}  // namespace

bool DeviceIdentity::matches(const QSerialPortInfo& info) const {
  const bool has_usb = vendor_id && product_id;
  if (!has_usb) return !info.hasVendorIdentifier();  // a pty stays a pty: no USB device in its place
  if (!info.hasVendorIdentifier() || !info.hasProductIdentifier()) return false;
  if (info.vendorIdentifier() != *vendor_id || info.productIdentifier() != *product_id) return false;
  if (!serial_number.isEmpty()) return info.serialNumber() == serial_number;
  return true;
}

SerialTransport::SerialTransport(SerialConfig config, QObject* parent)
    : Transport(parent), config_(std::move(config)) {
  presence_timer_.setInterval(config_.presence_poll_ms);
  presence_timer_.callOnTimeout(this, &SerialTransport::poll_presence);
  reconnect_timer_.setInterval(config_.reconnect_poll_ms);
  reconnect_timer_.callOnTimeout(this, &SerialTransport::poll_reconnect);
}

SerialTransport::~SerialTransport() {
  presence_timer_.stop();
  reconnect_timer_.stop();
  if (port_) port_->close();
}

bool SerialTransport::open() {
  if (is_open()) return true;
  const QString location = location_of(config_.port);
  if (resolve(location).isEmpty()) {
    error_ = QStringLiteral("%1: no such device").arg(config_.port);
    return false;
  }
  if (!open_port(location)) return false;
  if (!identified_) {
    identity_.path = config_.port;
    identity_.system_location = resolve(location);
    if (const auto info = port_info_at(identity_.system_location)) {
      if (info->hasVendorIdentifier() && info->hasProductIdentifier()) {
        identity_.vendor_id = info->vendorIdentifier();
        identity_.product_id = info->productIdentifier();
        identity_.serial_number = info->serialNumber();
      }
    }
    identified_ = true;
  }
  return true;
}

bool SerialTransport::open_port(const QString& location) {
  auto port = std::make_unique<QSerialPort>();
  port->setPortName(resolve(location));
  port->setBaudRate(config_.baud);
  port->setDataBits(QSerialPort::Data8);
  port->setParity(QSerialPort::NoParity);
  port->setStopBits(QSerialPort::OneStop);
  port->setFlowControl(QSerialPort::NoFlowControl);
  if (!port->open(QIODevice::ReadWrite)) {
    error_ = QStringLiteral("%1: %2").arg(config_.port, port->errorString());
    return false;
  }
  // Some drivers ignore the settings before open; set them again on the open port.
  port->setBaudRate(config_.baud);
  QObject::connect(port.get(), &QSerialPort::readyRead, this, &SerialTransport::on_ready_read);
  QObject::connect(port.get(), &QSerialPort::errorOccurred, this,
                   [this](QSerialPort::SerialPortError e) { on_error(static_cast<int>(e)); });
  port_ = std::move(port);
  opened_node_ = resolve(location);
  error_.clear();
  presence_timer_.start();
  return true;
}

void SerialTransport::close() {
  reconnect_timer_.stop();
  presence_timer_.stop();
  reconnecting_ = false;
  if (port_ && port_->isOpen()) {
    port_->close();
    emit closed();
  }
}

bool SerialTransport::is_open() const {
  return port_ && port_->isOpen();
}

bool SerialTransport::write(const QByteArray& bytes) {
  if (!is_open()) return false;
  return port_->write(bytes) == bytes.size();
}

TransportDescription SerialTransport::description() const {
  TransportDescription d;
  d.kind = QStringLiteral("serial");
  d.port = config_.port;
  d.system_location = is_open() ? opened_node_ : identity_.system_location;
  d.vendor_id = identity_.vendor_id;
  d.product_id = identity_.product_id;
  d.serial_number = identity_.serial_number;
  return d;
}

void SerialTransport::on_error(int error) {
  switch (static_cast<QSerialPort::SerialPortError>(error)) {
    case QSerialPort::ResourceError:
    case QSerialPort::DeviceNotFoundError:
    case QSerialPort::ReadError:
    case QSerialPort::WriteError:
      lost(port_ ? port_->errorString() : QStringLiteral("device error"));
      break;
    default:
      break;  // timeouts, parity or framing noise: not a lost device
  }
}

void SerialTransport::on_ready_read() {
  if (!port_) return;
  const QByteArray bytes = port_->readAll();
  if (!bytes.isEmpty()) emit bytes_received(bytes);
}

void SerialTransport::lost(const QString& reason) {
  if (!is_open()) return;
  presence_timer_.stop();
  error_ = QStringLiteral("%1: device lost (%2)").arg(config_.port, reason);
  port_->close();
  if (config_.auto_reconnect) {
    reconnecting_ = true;
    reconnect_timer_.start();
  }
  emit error_occurred(error_);
}

void SerialTransport::poll_presence() {
  if (!is_open()) return;
  if (!QFileInfo::exists(opened_node_)) {
    lost(QStringLiteral("%1 disappeared").arg(opened_node_));
    return;
  }
  // A path-identified device (pty, symlink): the path must still lead to the node we have open.
  if (!identity_.vendor_id) {
    const QString now = resolve(location_of(config_.port));
    if (now != opened_node_) lost(QStringLiteral("%1 now leads elsewhere").arg(config_.port));
  }
}

std::optional<QString> SerialTransport::find_device() const {
  if (!identity_.serial_number.isEmpty()) {
    for (const QSerialPortInfo& info : QSerialPortInfo::availablePorts()) {
      if (identity_.matches(info)) return info.systemLocation();
    }
    return std::nullopt;
  }
  const QString location = location_of(config_.port);
  const QString node = resolve(location);
  if (node.isEmpty()) return std::nullopt;
  const auto info = port_info_at(node);
  if (identity_.vendor_id) {
    if (!info || !identity_.matches(*info)) return std::nullopt;
  } else if (info && !identity_.matches(*info)) {
    return std::nullopt;  // a USB device now sits where the pty was: not ours
  }
  return location;
}

void SerialTransport::poll_reconnect() {
  if (!reconnecting_) {
    reconnect_timer_.stop();
    return;
  }
  const auto location = find_device();
  if (!location) return;
  if (!open_port(*location)) return;  // present but not openable yet (udev permissions): retry
  reconnecting_ = false;
  reconnect_timer_.stop();
  emit reopened();
}

}  // namespace ts::link::station
