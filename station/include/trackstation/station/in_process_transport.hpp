#pragma once
// Transport to the simulated robot in this process: firmware::host::HostSystem (the bridge and robot
// firmware applications on the host HAL, a simulated radio, core's robot plant) on its own clock.
//
// write() goes to HostSystem::serial_write(). A QTimer advances the simulated time in steps of
// step_ms: by the wall-clock time elapsed times `speed` (speed 0: as fast as possible, up to
// max_steps_per_turn steps per event-loop turn; a lag of more than one turn's steps, after the event
// loop was stalled, is dropped rather than caught up); after each step the bridge's serial output is
// delivered (bytes_received) and time_advanced() is emitted, so the Session's heartbeats and
// timeouts run on simulated time. now_ms() is HostSystem::now_ms().
//
// Fault knobs for tests: unplug() makes the transport report the device gone (the simulated robot
// keeps running, the bridge's output is discarded), replug() brings it back (reopened()).
//
// Thread: the Qt main thread (see link/station's transport.hpp).

#include <cstdint>
#include <functional>
#include <memory>

#include <QElapsedTimer>
#include <QTimer>

#include "trackstation/firmware/host_system.hpp"
#include "trackstation/link/station/transport.hpp"

namespace ts::station {

struct InProcessConfig {
  firmware::host::HostSystemConfig system;
  double speed = 1.0;            ///< simulated seconds per wall-clock second; 0: as fast as possible
  std::uint32_t step_ms = 5;     ///< [ms] simulated time between deliveries
  int timer_interval_ms = 5;     ///< [ms] wall clock between timer turns (speed > 0)
  int max_steps_per_turn = 200;  ///< bounds one event-loop turn (keeps the loop responsive)
  bool use_timer = true;         ///< false: nothing moves unless the owner calls step() (tests)
  /// [ms] the wall clock the timer's turns are measured on; empty: a QElapsedTimer (tests give a fake)
  std::function<std::int64_t()> wall_clock_ms;
};

class InProcessTransport final : public link::station::Transport {
  Q_OBJECT
 public:
  explicit InProcessTransport(InProcessConfig config, QObject* parent = nullptr);
  ~InProcessTransport() override;

  bool open() override;
  void close() override;
  bool is_open() const override { return open_; }
  bool write(const QByteArray& bytes) override;
  link::station::TransportDescription description() const override;
  QString error_string() const override { return error_; }
  std::uint64_t now_ms() const override;

  /// The simulated system (ground truth, counters, radio knobs). Null before open().
  firmware::host::HostSystem* system() { return system_.get(); }
  /// Advances simulated time by `steps` steps at once (also when the timer is not used).
  void step(int steps = 1);

  void unplug();
  void replug();

 private:
  void on_timer();

  InProcessConfig config_;
  std::unique_ptr<firmware::host::HostSystem> system_;
  bool open_ = false;
  bool unplugged_ = false;
  QString error_;
  QTimer timer_;
  std::int64_t wall_ms() const;

  QElapsedTimer wall_;
  std::int64_t last_wall_ms_ = 0;
  double budget_ms_ = 0;
};

}  // namespace ts::station
