# Trajectory designer tests: real widgets driven by QTest on the offscreen platform (custom main).
add_executable(ts_ui_designer_tests
  main.cpp
  designer_test.cpp
)
get_filename_component(TS_DESIGNER_TEST_RESOURCES "${CMAKE_CURRENT_SOURCE_DIR}/../../resources" ABSOLUTE)
target_compile_definitions(ts_ui_designer_tests PRIVATE TS_RESOURCES_DIR="${TS_DESIGNER_TEST_RESOURCES}")
find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
target_link_libraries(ts_ui_designer_tests PRIVATE ts_ui ts::test_support QCustomPlotQt6::QCustomPlotQt6 Qt6::PrintSupport
                      Qt6::Widgets Qt6::Test GTest::gtest)
ts_set_warnings(ts_ui_designer_tests)
gtest_discover_tests(ts_ui_designer_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
