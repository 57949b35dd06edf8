#include "trackstation/link/station/core/events.hpp"

#include <type_traits>

#include "format.hpp"

namespace ts::link::station {

std::string text(const LinkEvent& e) {
  return std::visit(
      [](const auto& ev) -> std::string {
        using T = std::decay_t<decltype(ev)>;
        if constexpr (std::is_same_v<T, events::LinkStateChanged>) {
          return std::string("link ") + to_string(ev.state) + ": " + ev.reason;
        } else if constexpr (std::is_same_v<T, events::BridgeHello>) {
          return "bridge said Hello (firmware " + std::to_string(ev.bridge.firmware_major) + "." +
                 std::to_string(ev.bridge.firmware_minor) + "." + std::to_string(ev.bridge.firmware_patch) +
                 ")";
        } else if constexpr (std::is_same_v<T, events::VersionMismatch>) {
          return ev.text;
        } else if constexpr (std::is_same_v<T, events::RobotRestarted>) {
          const std::string robot = "robot " + std::to_string(ev.robot_id);
          if (!ev.by_uptime) return robot + " said Hello again (it restarted?)";
          return robot + " restarted (its uptime went back from " +
                 detail::format("%.1f", ev.uptime_before_ms / 1000.0) + " s to " +
                 detail::format("%.1f", ev.uptime_after_ms / 1000.0) + " s)";
        } else if constexpr (std::is_same_v<T, events::RequestUnconfirmed>) {
          return ev.request == MessageType::kStop ? "Stop not confirmed by the robot"
                                                  : "EmergencyStop not confirmed by the robot";
        } else if constexpr (std::is_same_v<T, events::RobotStateChanged>) {
          return std::string("robot state ") + to_string(ev.state) +
                 (ev.source == StateSource::kTelemetry ? " (from telemetry flags)" : "");
        } else if constexpr (std::is_same_v<T, events::DeviceBack>) {
          return "device back: " + ev.description;
        } else if constexpr (std::is_same_v<T, events::Reconnected>) {
          return ev.description;
        } else {
          return {};
        }
      },
      e);
}

}  // namespace ts::link::station
