# firmware/: the HAL (interfaces), the robot and bridge applications on it, and the host backend.
# Board backends (mps2 for QEMU, k64f) are issue 6.
add_subdirectory(hal)
add_subdirectory(robot)
add_subdirectory(bridge)
add_subdirectory(host)
