# ui/: Qt Widgets.
#   ts_ui   plots with QCustomPlot, shared by the headless commands and the GUI: the run plots, the
#           report, the plots of compare and sweep, the live plots with their telemetry buffer, the
#           replay timeline, and the trajectory designer
#   ts_gui  the main window and its docks, on the station's composition root (ts_station)
find_package(Qt6 6.4 REQUIRED COMPONENTS Svg SerialPort)  # SVG export of the plots; port lists

# The Q_OBJECT headers are listed so AUTOMOC sees them.
add_library(ts_ui STATIC
  src/plot_style.cpp            # the plot-style kit: colours, font, pens, padding, screen theme, SVG
  src/run_plots.cpp             # run and trajectory plots: what they draw
  src/run_plot_parts.cpp        # their parts: decimation, graphs, markers, printed axes and legends
  src/run_plots_fit.cpp         # compact screen style, tick fitting
  src/run_plots_output.cpp      # the link plot; PNG/SVG rendering and files
  src/report.cpp                # run report (plots, metrics.json, report.html), --fail-if thresholds, the run CSV
  src/comparison_plots.cpp      # compare and sweep: overlaid runs, metrics table image, heat map (QCPColorMap)
  include/trackstation/ui/telemetry_buffer.hpp
  include/trackstation/ui/live_plots.hpp
  include/trackstation/ui/replay_timeline.hpp
  src/telemetry_buffer.cpp      # columns + min/max envelope levels, bounded
  src/live_plots.cpp            # XY, velocities, errors: construction, theme, data in, export
  src/live_plots_time.cpp       # cursor, follow mode, time range, mouse and keyboard
  src/live_plots_draw.cpp       # the replot: series, marks, readout, XY path, glyph
  src/plot_style_screen.cpp     # the kit's screen axes, legends, marks, export
  src/plot_style_print.cpp      # the kit's printed axes, boxed frames, legends, title row
  src/replay_timeline.cpp       # seek slider with events, play/pause, speed, step
  include/trackstation/ui/trajectory_designer.hpp
  src/designer/designer_model.cpp       # Design: validation, presets <-> trajectory documents
  src/designer/designer_preview.cpp     # path, feedforward and wheel plots with violations, list
  src/designer/trajectory_designer.cpp  # the widget: general editors, validation, undo commands
  src/designer/designer_files.cpp       # its actions, open, import, save, dialogs
  src/designer/page.cpp                 # the preset page interface's helpers
  src/designer/square_page.cpp          # one file per preset page
  src/designer/arc_sequence_page.cpp
  src/designer/segment_page.cpp
  src/designer/figure_eight_page.cpp
  src/designer/file_page.cpp
  src/designer/spin_box.cpp             # exact values, drag sessions, no wheel without focus
  src/designer/cells.cpp                # table cells: exact values behind text, parsing
)
add_library(ts::ui ALIAS ts_ui)
target_include_directories(ts_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# TelemetrySample (link/protocol: no Qt, no heap) is what the plots draw.
target_link_libraries(ts_ui
  PUBLIC ts::core ts::formats ts::link_protocol Qt6::Widgets
  PRIVATE QCustomPlotQt6::QCustomPlotQt6 Qt6::PrintSupport Qt6::Svg)
# Link against the shared QCustomPlot library (import declarations instead of inline definitions).
target_compile_definitions(ts_ui PUBLIC QCUSTOMPLOT_USE_LIBRARY)
target_compile_features(ts_ui PUBLIC cxx_std_20)
set_target_properties(ts_ui PROPERTIES AUTOMOC ON)
ts_set_warnings(ts_ui)

# ts_gui: the station controller (a station::Connection and, per run, a station::Run), the
# connection, robot, link health, gains, run and events panels, and the window that ties them to the
# live plots, the trajectory designer and log replay.
add_library(ts_gui STATIC
  include/trackstation/ui/window/station_controller.hpp
  src/window/station_controller.cpp
  include/trackstation/ui/window/panels.hpp
  src/window/panels.cpp
  include/trackstation/ui/window/connection_panel.hpp
  src/window/connection_panel.cpp
  include/trackstation/ui/window/gains_panel.hpp
  src/window/gains_panel.cpp
  include/trackstation/ui/window/run_panel.hpp
  src/window/run_panel.cpp
  include/trackstation/ui/window/banner.hpp
  src/window/banner.cpp                # the message bar with actions
  src/window/emergency_stop_filter.cpp # Esc / Space stop, whatever has focus
  include/trackstation/ui/window/main_window.hpp
  src/window/main_window.cpp           # widgets, wiring, the run, the title
  src/window/main_window_layout.cpp    # docks, first-start geometry and layout, settings
  src/window/main_window_menus.cpp     # menus and their dialogs
  src/window/main_window_replay.cpp    # replay of a log, the crash-log offer
)
add_library(ts::gui ALIAS ts_gui)
target_include_directories(ts_gui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ts_gui
  PUBLIC ts_ui ts::station ts::link_station ts::logs_station Qt6::Widgets
  PRIVATE ts::formats ts::logs Qt6::SerialPort)
set_target_properties(ts_gui PROPERTIES AUTOMOC ON)
ts_set_warnings(ts_gui)
