#pragma once
// The main window's settings keys and layout constants (private to ts_gui), shared by its files.

namespace ts::ui::window {

inline constexpr int kDockMinWidth = 220;  // px: a side dock narrower than its panel scrolls it
inline constexpr const char* kKeyGeometry = "window/geometry";
inline constexpr const char* kKeyState = "window/state";
inline constexpr const char* kKeyDesignerSplit = "window/designer_split";  // editor, preview [px]
inline constexpr const char* kKeyDesignerSplitVertical = "window/designer_split_vertical";
inline constexpr const char* kKeyConnectionKind = "connection/kind";
inline constexpr const char* kKeyPort = "connection/port";
inline constexpr const char* kKeyBaud = "connection/baud";
inline constexpr const char* kKeyAutoReconnect = "connection/auto_reconnect";
inline constexpr const char* kKeyTrajectory = "trajectory/last_file";
inline constexpr const char* kKeyLogDir = "logs/dir";
inline constexpr const char* kKeyOpenLog = "logs/open_log";  // set while a run log is being written

}  // namespace ts::ui::window
