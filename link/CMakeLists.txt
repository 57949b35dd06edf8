# link/: the bridge protocol and the station's side of it.
#   protocol/      ts_link_protocol: portable C++ (no Qt, no heap, no exceptions) the firmware compiles too
#   station/core/  ts_station_core:  the station's link logic without I/O (no Qt, no clock, no threads)
#   station/       ts_link_station:  the Qt edge: Transport, SerialTransport, Session, RunProcedure
add_subdirectory(protocol)
add_subdirectory(station/core)
add_subdirectory(station)
