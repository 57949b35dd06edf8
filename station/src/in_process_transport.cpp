#include "trackstation/station/in_process_transport.hpp"

#include <algorithm>
#include <array>

namespace ts::station {

InProcessTransport::InProcessTransport(InProcessConfig config, QObject* parent)
    : link::station::Transport(parent), config_(std::move(config)) {
  if (config_.step_ms == 0) config_.step_ms = 1;
  timer_.setInterval(config_.speed > 0 ? config_.timer_interval_ms : 0);
  timer_.callOnTimeout(this, &InProcessTransport::on_timer);
  wall_.start();
}

InProcessTransport::~InProcessTransport() = default;

bool InProcessTransport::open() {
  if (open_) return true;
  if (!system_) system_ = std::make_unique<firmware::host::HostSystem>(config_.system);
  open_ = true;
  unplugged_ = false;
  last_wall_ms_ = wall_ms();
  budget_ms_ = 0;
  if (config_.use_timer) timer_.start();
  return true;
}

void InProcessTransport::close() {
  timer_.stop();
  if (open_) {
    open_ = false;
    emit closed();
  }
}

bool InProcessTransport::write(const QByteArray& bytes) {
  if (!open_ || !system_) return false;
  system_->serial_write(std::span<const std::uint8_t>(
      reinterpret_cast<const std::uint8_t*>(bytes.constData()), static_cast<std::size_t>(bytes.size())));
  return true;
}

link::station::TransportDescription InProcessTransport::description() const {
  link::station::TransportDescription d;
  d.kind = QStringLiteral("in-process");
  d.port = config_.speed > 0 ? QStringLiteral("simulated robot (x%1)").arg(config_.speed)
                             : QStringLiteral("simulated robot (as fast as possible)");
  return d;
}

std::uint64_t InProcessTransport::now_ms() const {
  return system_ ? system_->now_ms() : 0;
}

void InProcessTransport::step(int steps) {
  if (!system_) return;
  std::array<std::uint8_t, 4096> buffer{};
  for (int i = 0; i < steps; ++i) {
    system_->advance_ms(config_.step_ms);
    for (;;) {
      const std::size_t n = system_->serial_read(buffer);
      if (n == 0) break;
      if (open_ && !unplugged_)
        emit bytes_received(
            QByteArray(reinterpret_cast<const char*>(buffer.data()), static_cast<qsizetype>(n)));
      if (n < buffer.size()) break;
    }
    emit time_advanced();
  }
}

void InProcessTransport::on_timer() {
  if (!system_) return;
  int steps = config_.max_steps_per_turn;
  if (config_.speed > 0) {
    const std::int64_t now = wall_ms();
    budget_ms_ += static_cast<double>(now - last_wall_ms_) * config_.speed;
    last_wall_ms_ = now;
    steps = std::min(steps, static_cast<int>(budget_ms_ / config_.step_ms));
    budget_ms_ -= static_cast<double>(steps) * config_.step_ms;
    // Behind by more than one turn (the event loop was stalled): the lag is dropped, not caught up
    // in a burst, so a stall pauses the simulated robot instead of fast-forwarding it.
    budget_ms_ = std::min(budget_ms_, static_cast<double>(config_.max_steps_per_turn) * config_.step_ms);
  }
  step(steps);
}

std::int64_t InProcessTransport::wall_ms() const {
  return config_.wall_clock_ms ? config_.wall_clock_ms() : wall_.elapsed();
}

void InProcessTransport::unplug() {
  if (!open_ || unplugged_) return;
  unplugged_ = true;
  open_ = false;
  error_ = QStringLiteral("simulated robot: unplugged");
  emit error_occurred(error_);
}

void InProcessTransport::replug() {
  if (!unplugged_) return;
  unplugged_ = false;
  open_ = true;
  error_.clear();
  emit reopened();
}

}  // namespace ts::station
