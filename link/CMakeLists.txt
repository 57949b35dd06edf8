# link/: the bridge protocol. protocol/ is portable C++ (no Qt, no heap, no exceptions) that the firmware
# compiles too; the station side (Qt SerialPort, sessions) will sit beside it later.
add_subdirectory(protocol)
add_subdirectory(station)  # the station side: Qt SerialPort transport, session
