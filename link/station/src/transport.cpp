#include "trackstation/link/station/transport.hpp"

namespace ts::link::station {

QString TransportDescription::text() const {
  QString s = kind + ' ' + port;
  if (!system_location.isEmpty() && system_location != port) s += QStringLiteral(" -> ") + system_location;
  if (vendor_id && product_id) {
    s += QStringLiteral(" (VID 0x%1 PID 0x%2")
             .arg(*vendor_id, 4, 16, QLatin1Char('0'))
             .arg(*product_id, 4, 16, QLatin1Char('0'));
    if (!serial_number.isEmpty()) s += QStringLiteral(" SN ") + serial_number;
    s += ')';
  }
  return s;
}

Transport::Transport(QObject* parent) : QObject(parent) {
  wall_.start();
}

Transport::~Transport() = default;

std::uint64_t Transport::now_ms() const {
  return static_cast<std::uint64_t>(wall_.elapsed());
}

}  // namespace ts::link::station
