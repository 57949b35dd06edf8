# ts_link_station: the station's side of the link (Qt Core + Qt SerialPort): the Transport seam
# (serial port, in-process simulated robot), the Session (handshake, heartbeats, parameters, upload,
# run control, telemetry, link statistics, reconnect) and the RunProcedure on top of it.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core SerialPort)

add_library(ts_link_station STATIC
  include/trackstation/link/station/transport.hpp
  include/trackstation/link/station/serial_transport.hpp
  include/trackstation/link/station/session.hpp
  src/transport.cpp
  src/serial_transport.cpp
  src/session.cpp
  include/trackstation/link/station/run_procedure.hpp
  src/run_procedure.cpp
)
add_library(ts::link_station ALIAS ts_link_station)
target_include_directories(ts_link_station PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ts_link_station PUBLIC ts::link_protocol ts::core Qt6::Core Qt6::SerialPort)
set_target_properties(ts_link_station PROPERTIES AUTOMOC ON)
ts_set_warnings(ts_link_station)

# The in-process transport needs the firmware's host system (ts_fw_host), which may be defined after
# this directory or not at all yet: decide at the end of the top-level configure.
function(ts_link_station_attach_fw_host)
  if(TARGET ts_fw_host)
    target_sources(ts_link_station PRIVATE
      ${TS_LINK_STATION_DIR}/include/trackstation/link/station/in_process_transport.hpp
      ${TS_LINK_STATION_DIR}/src/in_process_transport.cpp)
    target_link_libraries(ts_link_station PUBLIC ts_fw_host)
    target_compile_definitions(ts_link_station PUBLIC TS_HAVE_FW_HOST=1)
  endif()
endfunction()
set(TS_LINK_STATION_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL ts_link_station_attach_fw_host)
