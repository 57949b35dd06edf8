# The firmware cross build: its own CMake project, configured with
# cmake/toolchains/arm-none-eabi.cmake (the top-level build runs it through ExternalProject, see
# firmware/cross/superbuild.cmake). It compiles, for the Cortex-M4F, the same sources the host build
# compiles: link/protocol, the robot and bridge applications, the HAL interfaces and core's header-only
# control law (in float), plus the start-up runtime and the board backends, which link the images
# (<name>.elf and <name>.map in images/ of this build directory):
#   firmware/board/k64f  robot-k64f.elf, bridge-k64f.elf (FRDM-K64F)
#   firmware/board/mps2  the QEMU mps2-an386 image
cmake_minimum_required(VERSION 3.25)
project(TrackStationFirmware VERSION 0.1.0 LANGUAGES C CXX ASM)

if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "firmware/cross is the Cortex-M4F build: configure it with "
                      "-DCMAKE_TOOLCHAIN_FILE=<repo>/cmake/toolchains/arm-none-eabi.cmake")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

get_filename_component(TS_SOURCE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(TS_FIRMWARE_DIR "${TS_SOURCE_ROOT}/firmware")
set(TS_FIRMWARE_IMAGE_DIR "${CMAKE_BINARY_DIR}/images" CACHE PATH "Where the firmware images (.elf, .map) go")
# The project's options and ts_set_warnings() (the same warning flags as the host build).
include("${TS_SOURCE_ROOT}/cmake/TsOptions.cmake")
include("${CMAKE_CURRENT_SOURCE_DIR}/cmake/TsFirmwareImage.cmake")

# Portable code shared with the host build. The directories' sources are taken whole: link/protocol
# and the applications are written for the target (no heap, no exceptions, no RTTI).
file(GLOB TS_FW_LINK_PROTOCOL_SOURCES CONFIGURE_DEPENDS "${TS_SOURCE_ROOT}/link/protocol/src/*.cpp")
file(GLOB TS_FW_ROBOT_SOURCES CONFIGURE_DEPENDS "${TS_FIRMWARE_DIR}/robot/src/*.cpp")
file(GLOB TS_FW_BRIDGE_SOURCES CONFIGURE_DEPENDS "${TS_FIRMWARE_DIR}/bridge/src/*.cpp")

# core: only the header-only parts (kinematics, odometry, the templated control law); core's .cpp
# files (trajectories, plants, runner) are host code and use the heap.
add_library(ts_fw_core INTERFACE)
target_include_directories(ts_fw_core INTERFACE "${TS_SOURCE_ROOT}/core/include")

add_library(ts_fw_hal INTERFACE)
target_include_directories(ts_fw_hal INTERFACE "${TS_FIRMWARE_DIR}/hal/include")

add_library(ts_fw_link_protocol STATIC ${TS_FW_LINK_PROTOCOL_SOURCES})
target_include_directories(ts_fw_link_protocol PUBLIC "${TS_SOURCE_ROOT}/link/protocol/include")
ts_set_warnings(ts_fw_link_protocol)

add_library(ts_fw_robot STATIC ${TS_FW_ROBOT_SOURCES})
target_include_directories(ts_fw_robot PUBLIC "${TS_FIRMWARE_DIR}/robot/include")
target_link_libraries(ts_fw_robot PUBLIC ts_fw_hal ts_fw_link_protocol ts_fw_core)
ts_set_warnings(ts_fw_robot)

add_library(ts_fw_bridge STATIC ${TS_FW_BRIDGE_SOURCES})
target_include_directories(ts_fw_bridge PUBLIC "${TS_FIRMWARE_DIR}/bridge/include")
target_link_libraries(ts_fw_bridge PUBLIC ts_fw_hal ts_fw_link_protocol)
ts_set_warnings(ts_fw_bridge)

# Start-up (reset handler, RAM set-up, constructors) and the C++ ABI stubs every image links.
add_library(ts_fw_runtime STATIC runtime/startup.cpp runtime/cxx_runtime.cpp)
target_include_directories(ts_fw_runtime PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/runtime")
target_link_libraries(ts_fw_runtime PRIVATE ts_fw_float_only)
ts_set_warnings(ts_fw_runtime)

# Board backends and their images: every firmware/board/<board>/CMakeLists.txt (each calls
# ts_firmware_image()). The glob is re-checked on every build, so a board directory that appears later
# (firmware/board/mps2) joins without reconfiguring by hand.
file(GLOB TS_FW_BOARD_LISTS CONFIGURE_DEPENDS "${TS_FIRMWARE_DIR}/board/*/CMakeLists.txt")
foreach(board_list IN LISTS TS_FW_BOARD_LISTS)
  get_filename_component(board_dir "${board_list}" DIRECTORY)
  get_filename_component(board "${board_dir}" NAME)
  add_subdirectory("${board_dir}" "board/${board}")
endforeach()
