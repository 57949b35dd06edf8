# ts_station: the composition root, above link/station, logs and firmware/host and below ui. It
# holds the in-process simulated robot's Transport (the firmware applications on the host HAL) and
# the one place that builds transport, session, run procedure and run log from a connection choice
# (Connection, Run); `trackstation run` and the GUI's StationController both use it.
add_library(ts_station STATIC
  include/trackstation/station/in_process_transport.hpp
  include/trackstation/station/connection.hpp
  include/trackstation/station/run.hpp
  src/in_process_transport.cpp
  src/connection.cpp
  src/run.cpp
)
add_library(ts::station ALIAS ts_station)
target_include_directories(ts_station PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ts_station
  PUBLIC ts::link_station ts::logs ts::logs_station ts::fw_host ts::core Qt6::Core
  PRIVATE ts::formats)
target_compile_definitions(ts_station PRIVATE TS_VERSION="${PROJECT_VERSION}")
set_target_properties(ts_station PROPERTIES AUTOMOC ON)
ts_set_warnings(ts_station)
