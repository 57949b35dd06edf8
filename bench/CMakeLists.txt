# Benchmarks: their own targets, not run by ctest. See docs/performance.md for the commands.
add_executable(ts_core_bench core_bench.cpp)
target_link_libraries(ts_core_bench PRIVATE ts::core ts::fixtures benchmark::benchmark)
ts_set_warnings(ts_core_bench)

# Link: deframer throughput, the simulated 2,000-sample upload, the telemetry link budget.
add_executable(ts_link_bench link_bench.cpp)
target_link_libraries(ts_link_bench PRIVATE ts::link_protocol ts::fixtures benchmark::benchmark)
ts_set_warnings(ts_link_bench)

# Logs and reports: a one-hour 100 Hz log written, read and reported (docs/performance.md).
add_executable(ts_report_bench report_bench.cpp)
target_link_libraries(ts_report_bench PRIVATE ts::core ts::logs ts_ui Qt6::Widgets)
ts_set_warnings(ts_report_bench)

# GUI: the live plots with an hour of 100 Hz telemetry: append per sample, replots.
add_executable(ts_ui_bench ui_bench.cpp)
target_link_libraries(ts_ui_bench PRIVATE ts_ui ts::core ts::fixtures QCustomPlotQt6::QCustomPlotQt6 Qt6::Widgets
                      benchmark::benchmark)
ts_set_warnings(ts_ui_bench)

# Sweeps: the 50 x 50 gain sweep of the paper square on the robot plant, 1..N threads.
add_executable(ts_sweep_bench sweep_bench.cpp)
target_link_libraries(ts_sweep_bench PRIVATE ts::core ts::fixtures)
ts_set_warnings(ts_sweep_bench)
