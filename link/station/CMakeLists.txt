# ts_link_station: the station's Qt edge of the link (Qt Core + Qt SerialPort): the Transport seam and
# the serial port behind it, the Session (the Qt adapter of ts_station_core's StationLink) and the
# RunProcedure on top of it. The in-process simulated robot's transport is in station/ (ts_station),
# so nothing here includes the firmware.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core SerialPort)

add_library(ts_link_station STATIC
  include/trackstation/link/station/transport.hpp
  include/trackstation/link/station/serial_transport.hpp
  include/trackstation/link/station/session.hpp
  include/trackstation/link/station/run_procedure.hpp
  src/transport.cpp
  src/serial_transport.cpp
  src/session.cpp
  src/run_procedure.cpp
)
add_library(ts::link_station ALIAS ts_link_station)
target_include_directories(ts_link_station PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ts_link_station PUBLIC ts::station_core ts::link_protocol ts::core Qt6::Core Qt6::SerialPort)
set_target_properties(ts_link_station PROPERTIES AUTOMOC ON)
ts_set_warnings(ts_link_station)
