#pragma once
// Transport over a serial port (QSerialPort): a USB CDC device of the bridge, or the pseudo-terminal
// of trackstation-robot-sim (its path or its --link symlink).
//
// Line settings: the given baud rate, 8N1, no flow control.
//
// Device loss: QSerialPort's ResourceError (read/write fails: device unplugged, pty master closed),
// or the path disappearing while open (checked by a poll timer), is reported by error_occurred()
// and the port is closed. With auto_reconnect the transport then polls every reconnect_poll_ms for
// the same device and reopens it (reopened()):
//   - the original device had a USB serial number: any port with that VID, PID and serial number;
//   - it had VID/PID but no serial number: the same path, and the port there must have that VID/PID;
//   - no USB identity (a pty, a symlink): the same path.
// It never attaches to a port whose identity differs from the original's.
//
// Thread: the Qt main thread (see transport.hpp).

#include <memory>

#include <QSerialPortInfo>
#include <QTimer>

#include "trackstation/link/station/transport.hpp"

class QSerialPort;

namespace ts::link::station {

struct SerialConfig {
  QString port;  ///< "/dev/ttyACM0", "ttyACM0", "/tmp/robot-link" (a symlink is followed)
  qint32 baud = 115200;
  bool auto_reconnect = true;
  int reconnect_poll_ms = 200;  ///< while waiting for the device to come back
  int presence_poll_ms = 250;   ///< while open: does the path still exist?
};

/// The identity used to recognise the device when it comes back.
struct DeviceIdentity {
  QString path;             ///< as configured
  QString system_location;  ///< resolved device node at the first open
  std::optional<std::uint16_t> vendor_id, product_id;
  QString serial_number;
  /// True if `info` (a port present now) may be this same device (rules above; the path check is
  /// SerialTransport's).
  bool matches(const QSerialPortInfo& info) const;
};

class SerialTransport final : public Transport {
  Q_OBJECT
 public:
  explicit SerialTransport(SerialConfig config, QObject* parent = nullptr);
  ~SerialTransport() override;

  bool open() override;
  void close() override;
  bool is_open() const override;
  bool write(const QByteArray& bytes) override;
  TransportDescription description() const override;
  QString error_string() const override { return error_; }

  /// True between error_occurred() and reopened() (polling for the device).
  bool reconnecting() const { return reconnecting_; }
  const DeviceIdentity& identity() const { return identity_; }

 private:
  bool open_port(const QString& location);
  void on_error(int error);
  void on_ready_read();
  void lost(const QString& reason);
  void poll_presence();
  void poll_reconnect();
  /// The port to open for the original device now, if it is present.
  std::optional<QString> find_device() const;

  SerialConfig config_;
  std::unique_ptr<QSerialPort> port_;
  DeviceIdentity identity_;
  QString opened_node_;  // the device node open now (symlinks resolved)
  bool identified_ = false;
  bool reconnecting_ = false;
  QString error_;
  QTimer presence_timer_;
  QTimer reconnect_timer_;
};

}  // namespace ts::link::station
