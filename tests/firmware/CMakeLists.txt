add_executable(ts_firmware_tests
  robot_test.cpp
  bridge_test.cpp
)
target_link_libraries(ts_firmware_tests PRIVATE ts::fw_host ts::link_protocol ts::core GTest::gtest_main)
ts_set_warnings(ts_firmware_tests)
gtest_discover_tests(ts_firmware_tests DISCOVERY_TIMEOUT 60)
