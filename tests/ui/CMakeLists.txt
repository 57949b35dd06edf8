# Plot tests: a QApplication on the offscreen platform (custom main), synthetic runs.
add_executable(ts_ui_tests
  main.cpp
  run_plots_test.cpp
  report_test.cpp
)
target_link_libraries(ts_ui_tests PRIVATE ts_ui QCustomPlotQt6::QCustomPlotQt6 Qt6::PrintSupport Qt6::Widgets GTest::gtest)
ts_set_warnings(ts_ui_tests)
gtest_discover_tests(ts_ui_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
