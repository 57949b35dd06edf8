#pragma once
// LivePlots' constants and the kit's names it uses (private to ts_ui), shared by live_plots.cpp
// (construction, theme, data in, export), live_plots_time.cpp (how the plots follow time: cursor,
// follow mode, ranges, mouse and keyboard) and live_plots_draw.cpp (what they draw: the replot).

#include <limits>

#include "plot_style.hpp"
#include "trackstation/ui/live_plots.hpp"

namespace ts::ui::live {

using Column = TelemetryBuffer::Column;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr int kTimerIntervalMs = 33;   // ~30 Hz
inline constexpr double kGlyphSizePx = 11.0;  // robot glyph: half its length in pixels
inline constexpr double kCursorGrabPx = 5.0;  // a press this close to the cursor line drags it
inline constexpr double kClickSlopPx = 4.0;   // a press and release closer than this is a click
using namespace ::ts::ui::plot;               // the kit

}  // namespace ts::ui::live
