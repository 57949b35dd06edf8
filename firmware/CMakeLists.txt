# firmware/: the HAL (interfaces), the robot and bridge applications on it, and the host backend.
# The board backends (firmware/board/mps2 for QEMU, firmware/board/k64f) build in the cross build
# (firmware/cross), not here.
add_subdirectory(hal)
add_subdirectory(robot)
add_subdirectory(bridge)
add_subdirectory(host)
