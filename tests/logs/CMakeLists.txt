# ts_logs: the MCAP writer and reader.
add_executable(ts_logs_tests
  log_test.cpp
  log_json_fast_test.cpp
)
target_link_libraries(ts_logs_tests PRIVATE ts::logs Qt6::Core GTest::gtest_main)
ts_set_warnings(ts_logs_tests)
gtest_discover_tests(ts_logs_tests DISCOVERY_TIMEOUT 60)

# CLI: simulate --log, run --log, report, export and replay, with the real trackstation executable.
add_executable(ts_logs_cli_tests
  log_cli_test.cpp
  replay_cli_test.cpp
)
target_link_libraries(ts_logs_cli_tests PRIVATE ts::logs ts::test_support Qt6::Core GTest::gtest_main)
target_compile_definitions(ts_logs_cli_tests PRIVATE
  TS_TRACKSTATION_EXE="$<TARGET_FILE:trackstation>"
  TS_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
add_dependencies(ts_logs_cli_tests trackstation)
ts_set_warnings(ts_logs_cli_tests)
gtest_discover_tests(ts_logs_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")

# MCAP validity checked by a reader that is not ours: @mcap/core from npm (node v20).
find_program(TS_NODE node REQUIRED)
find_program(TS_NPM npm REQUIRED)
add_test(NAME logs_mcap_validity
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap_validate.sh $<TARGET_FILE:trackstation>
          ${PROJECT_SOURCE_DIR}/resources ${CMAKE_CURRENT_BINARY_DIR}/mcap-validate)
set_tests_properties(logs_mcap_validity PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 600 ENVIRONMENT "QT_QPA_PLATFORM=offscreen")

# Replay: ReplayTransport/ReplayPlayer over a simulate log and a run log written in the test
# (the run through the composition root, ts_station, to the in-process robot).
add_executable(ts_logs_replay_tests
  replay_test.cpp
)
target_link_libraries(ts_logs_replay_tests PRIVATE ts::logs_station ts::station ts::formats ts::core ts::test_support
                      Qt6::Core GTest::gtest_main)
target_compile_definitions(ts_logs_replay_tests PRIVATE TS_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
ts_set_warnings(ts_logs_replay_tests)
gtest_discover_tests(ts_logs_replay_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
