# Live plots, telemetry buffer and replay timeline: a QApplication on the offscreen
# platform (custom main), real widgets driven with QTest.
find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
add_executable(ts_ui_plots_tests
  main.cpp
  telemetry_buffer_test.cpp
  live_plots_test.cpp
  replay_timeline_test.cpp
)
target_link_libraries(ts_ui_plots_tests PRIVATE ts_ui ts::fixtures ts::core ts::link_protocol QCustomPlotQt6::QCustomPlotQt6
                      Qt6::PrintSupport Qt6::Widgets Qt6::Test GTest::gtest)
ts_set_warnings(ts_ui_plots_tests)
gtest_discover_tests(ts_ui_plots_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
