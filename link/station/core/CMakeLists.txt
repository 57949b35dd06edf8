# ts_station_core: the station's side of the link without I/O (StationLink and its parts: handshake,
# heartbeats, retried requests, upload, telemetry pairing, robot state, link statistics). Fed bytes
# and the time, it gives back frames to write and typed events. Plain C++ on ts_link_protocol only:
# no Qt, no clock, no threads (docs/station.md).
add_library(ts_station_core STATIC
  include/trackstation/link/station/core/link_types.hpp
  include/trackstation/link/station/core/events.hpp
  include/trackstation/link/station/core/handshake.hpp
  include/trackstation/link/station/core/heartbeats.hpp
  include/trackstation/link/station/core/retried_request.hpp
  include/trackstation/link/station/core/robot_view.hpp
  include/trackstation/link/station/core/telemetry_pairing.hpp
  include/trackstation/link/station/core/station_upload.hpp
  include/trackstation/link/station/core/link_statistics.hpp
  include/trackstation/link/station/core/station_link.hpp
  src/format.hpp
  src/link_types.cpp
  src/events.cpp
  src/parts.cpp
  src/station_link.cpp
)
add_library(ts::station_core ALIAS ts_station_core)
target_include_directories(ts_station_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ts_station_core PUBLIC ts::link_protocol)
ts_set_warnings(ts_station_core)
