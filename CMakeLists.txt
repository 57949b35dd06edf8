cmake_minimum_required(VERSION 3.25)
project(TrackStation VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(TsOptions)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(muparser REQUIRED)
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets PrintSupport)
find_package(QCustomPlotQt6 REQUIRED)
find_package(ZLIB REQUIRED)  # the MCAP CRC-32 (logs); Qt links it already

# Lowest layer first; each directory uses only those above it in this list (docs/architecture.md).
add_subdirectory(core)      # plain C++: no Qt, no clock
add_subdirectory(link)      # protocol (no Qt, no heap), station core (no Qt, no clock), station's Qt edge
add_subdirectory(firmware)  # HAL, robot and bridge applications, host backend
add_subdirectory(formats)   # file formats (Qt Core): trajectory JSON, robot profile, CSV
add_subdirectory(logs)      # run logs (Qt Core): MCAP writer and reader, the live run's logger, replay
add_subdirectory(station)   # the composition root: the simulated robot's transport, connection and run wiring
add_subdirectory(ui)        # Qt Widgets: plots (QCustomPlot), designer, the main window
add_subdirectory(app)       # the trackstation and trackstation-robot-sim executables
# The Cortex-M4F firmware images: firmware/cross is its own CMake project (the ARM toolchain), built
# through ExternalProject unless TS_BUILD_FIRMWARE is off.
include(firmware/cross/superbuild.cmake)
add_subdirectory(packaging)  # cmake --install, the desktop entry, icons, metainfo, man pages, cpack -G DEB

if(TS_BUILD_TESTS OR TS_BUILD_BENCHMARKS)
  add_subdirectory(fixtures)  # test code shared by tests/ and bench/
endif()

if(TS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(TS_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
