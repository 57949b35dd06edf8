add_executable(ts_core_tests
  kinematics_test.cpp
  trajectory_test.cpp
  controller_test.cpp
  gain_design_test.cpp
  plant_test.cpp
  odometry_test.cpp
  arc_pose_test.cpp
  plant_oracle_test.cpp
  closed_loop_test.cpp
  feasibility_test.cpp
  metrics_test.cpp
  control_laws_test.cpp
  scenarios_test.cpp
  sweep_test.cpp
  sincos_test.cpp
  huge_pages_test.cpp
)
target_link_libraries(ts_core_tests PRIVATE ts::core ts::fixtures GTest::gtest_main)
ts_set_warnings(ts_core_tests)
gtest_discover_tests(ts_core_tests DISCOVERY_TIMEOUT 60)
