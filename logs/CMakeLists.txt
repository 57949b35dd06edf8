# ts_logs: the run log (MCAP, JSON messages with JSON Schemas; docs/log-format.md). Qt Core only
# (no Widgets); ts_core for the run's types, link protocol for the trajectory hash, zlib for the CRC-32.
add_library(ts_logs STATIC
  src/mcap_format.cpp
  src/log_json.cpp           # the channels, their schemas, encode and decode with Qt JSON
  src/log_json_fast.cpp      # hand-written decoders of telemetry and the header's samples
  src/log_writer.cpp
  src/log_reader.cpp
  src/run_log.cpp
)
add_library(ts::logs ALIAS ts_logs)
target_include_directories(ts_logs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ts_logs PUBLIC ts::core Qt6::Core PRIVATE ts::formats ts::link_protocol ZLIB::ZLIB)
ts_set_warnings(ts_logs)

# ts_logs_station: the log of a live run, fed by link::station::Session's signals (run --log), and
# its replay through the same Session (ReplayTransport, ReplayPlayer).
add_library(ts_logs_station STATIC
  src/session_logger.cpp
  include/trackstation/logs/replay.hpp
  src/replay.cpp
)
add_library(ts::logs_station ALIAS ts_logs_station)
target_include_directories(ts_logs_station PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ts_logs_station PUBLIC ts::logs ts::link_station Qt6::Core)
set_target_properties(ts_logs_station PROPERTIES AUTOMOC ON)
ts_set_warnings(ts_logs_station)
