#pragma once
// The station's byte pipe to a bridge: a serial port (SerialTransport), the in-process simulated
// robot (station::InProcessTransport, in station/) or a log replay (logs/) all implement Transport,
// so the Session above cannot tell them apart (simulation is a seam, not a mode).
//
// Thread: the Qt main thread. Every member is called there and every signal is emitted there
// (direct connections are fine). A Transport never blocks: write() queues, bytes_received()
// delivers whatever arrived.
//
// Time: now_ms() is the transport's clock. For a real device it is the wall clock (monotonic);
// for the simulated robot it is the simulator's own clock, so the session's heartbeats, timeouts
// and statistics run on the same time as the robot whatever the simulation speed.

#include <cstdint>
#include <optional>

#include <QByteArray>
#include <QElapsedTimer>
#include <QObject>
#include <QString>

namespace ts::link::station {

/// What a transport is attached to, for humans and for matching a device that comes back.
struct TransportDescription {
  QString kind;             ///< "serial", "in-process", "replay", "fake"
  QString port;             ///< the path or name given by the user ("/dev/ttyACM0", "/tmp/robot-link")
  QString system_location;  ///< the device node actually opened (symlinks resolved), if any
  std::optional<std::uint16_t> vendor_id, product_id;  ///< USB VID/PID when the OS reports them
  QString serial_number;                               ///< USB serial number, empty when unknown
  QString text() const;  ///< one line: "serial /dev/ttyACM0 (VID 0x0d28 PID 0x0204 SN 0240...)"
};

class Transport : public QObject {
  Q_OBJECT
 public:
  explicit Transport(QObject* parent = nullptr);
  ~Transport() override;

  /// Opens the device; false with error_string() on failure (no signal then).
  virtual bool open() = 0;
  /// Closes; emits closed(). No reconnection attempts afterwards.
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  /// Queues bytes for the device. Ignored (returns false) when not open.
  virtual bool write(const QByteArray& bytes) = 0;
  virtual TransportDescription description() const = 0;
  virtual QString error_string() const = 0;
  /// [ms] the transport's clock (see the header comment). Default: wall clock since construction.
  virtual std::uint64_t now_ms() const;

 signals:
  /// Bytes from the device, in order, in arbitrary chunks.
  void bytes_received(const QByteArray& bytes);
  /// The device failed or went away (unplugged, pty closed). The transport is closed afterwards;
  /// a transport that reconnects says so with reopened() once the same device is back.
  void error_occurred(const QString& message);
  /// Opened again after error_occurred (the same device came back), not on the first open().
  void reopened();
  void closed();
  /// The transport's clock moved (simulated transports, after each step); the session ticks on it.
  void time_advanced();

 private:
  QElapsedTimer wall_;
};

}  // namespace ts::link::station
