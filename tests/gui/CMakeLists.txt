# The main window (ts_gui) driven with QTest on the offscreen platform: a whole run on the simulated
# robot, the emergency-stop keys, a vanished serial device (a real pty), refused input, the crash-log
# offer and log replay. Settings and logs go to a temporary directory (QStandardPaths test mode).
find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
add_executable(ts_gui_tests
  main.cpp
  gui_test.cpp
)
target_link_libraries(ts_gui_tests PRIVATE ts_gui ts::fw_host ts::station_core ts::logs ts::test_support QCustomPlotQt6::QCustomPlotQt6 Qt6::Test GTest::gtest)
target_compile_definitions(ts_gui_tests PRIVATE TS_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
ts_set_warnings(ts_gui_tests)
gtest_discover_tests(ts_gui_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen" TIMEOUT 120)
# The first start on a screen exactly the size `trackstation gui` asks for (the offscreen platform's
# screen from a config file; its windows have a frame of a few pixels).
add_test(NAME gui.first_start_on_a_1600x1000_screen
  COMMAND ts_gui_tests --gtest_filter=GuiTest.FirstStartWindowAndFrameFitTheScreensAvailableArea)
set_tests_properties(gui.first_start_on_a_1600x1000_screen PROPERTIES TIMEOUT 120
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen:configfile=${CMAKE_CURRENT_SOURCE_DIR}/screen-1600x1000.json")
