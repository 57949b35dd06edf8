# trackstation-robot-sim: the robot and bridge firmware on the host backend behind a pseudo-terminal.
add_executable(trackstation-robot-sim
  main.cpp
  pty.cpp
)
target_link_libraries(trackstation-robot-sim PRIVATE ts::fw_host ts::core ts::formats Qt6::Core)
ts_set_warnings(trackstation-robot-sim)
target_compile_definitions(trackstation-robot-sim PRIVATE TS_VERSION="${PROJECT_VERSION}")
