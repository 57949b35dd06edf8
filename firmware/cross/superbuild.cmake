# Included by the top-level CMakeLists.txt: builds the firmware images (firmware/cross, its own CMake
# project) with the ARM cross toolchain through ExternalProject unless TS_BUILD_FIRMWARE is OFF; a missing
# toolchain is a configure error (scripts/install-deps.sh installs it), never a silent skip. The sub-build
# runs on every build of the top level (its own Ninja makes it a no-op when nothing changed) and always in RelWithDebInfo (the images one
# would flash), whatever the host build type or sanitizers.
#
# Exported to the top level (for tests/firmware_cross and the emulator tests):
#   TS_FIRMWARE_CROSS_ENABLED   ON when the sub-build is part of this build
#   TS_FIRMWARE_CROSS_TARGET    the ExternalProject target (add_dependencies on it to need the images)
#   TS_FIRMWARE_CROSS_BINARY_DIR the sub-build's directory
#   TS_FIRMWARE_IMAGE_DIR       where every image <name>.elf and <name>.map is (robot-k64f.elf, ...)
#   TS_ARM_NM, TS_ARM_OBJDUMP, TS_ARM_SIZE   the toolchain's binutils
# Options (cmake/TsOptions.cmake): TS_BUILD_FIRMWARE, TS_FIRMWARE_BUILD_TYPE.

set(TS_FIRMWARE_CROSS_ENABLED OFF)
if(NOT TS_BUILD_FIRMWARE)
  message(STATUS "Firmware cross build: off (TS_BUILD_FIRMWARE=OFF)")
  return()
endif()

find_program(TS_ARM_GCC arm-none-eabi-gcc)
find_program(TS_ARM_GXX arm-none-eabi-g++)
find_program(TS_ARM_NM arm-none-eabi-nm)
find_program(TS_ARM_OBJDUMP arm-none-eabi-objdump)
find_program(TS_ARM_SIZE arm-none-eabi-size)
if(NOT TS_ARM_GCC OR NOT TS_ARM_GXX OR NOT TS_ARM_NM OR NOT TS_ARM_OBJDUMP OR NOT TS_ARM_SIZE)
  message(FATAL_ERROR "Firmware cross build: arm-none-eabi-gcc/g++/binutils not found. Install them "
                      "(scripts/install-deps.sh), or configure with -DTS_BUILD_FIRMWARE=OFF to build without the "
                      "firmware images and their tests")
endif()

# The toolchain's C++ standard library is a package of its own (libstdc++-arm-none-eabi-newlib): without
# it the firmware fails to compile far from the cause (no <array>), so say so here.
file(WRITE "${CMAKE_BINARY_DIR}/CMakeFiles/ts-arm-cxx-probe.cpp" "#include <array>\n#include <cstddef>\n")
execute_process(COMMAND "${TS_ARM_GXX}" -std=c++20 -fsyntax-only "${CMAKE_BINARY_DIR}/CMakeFiles/ts-arm-cxx-probe.cpp"
                RESULT_VARIABLE _ts_arm_cxx_rc OUTPUT_QUIET ERROR_VARIABLE _ts_arm_cxx_err)
if(NOT _ts_arm_cxx_rc EQUAL 0)
  message(FATAL_ERROR "Firmware cross build: ${TS_ARM_GXX} has no C++ standard library (<array> not found). "
                      "Install libstdc++-arm-none-eabi-newlib (scripts/install-deps.sh), or configure with "
                      "-DTS_BUILD_FIRMWARE=OFF.\n${_ts_arm_cxx_err}")
endif()

include(ExternalProject)
set(TS_FIRMWARE_CROSS_ENABLED ON)
set(TS_FIRMWARE_CROSS_TARGET ts_firmware_cross)
set(TS_FIRMWARE_CROSS_BINARY_DIR "${CMAKE_BINARY_DIR}/firmware-cross")
set(TS_FIRMWARE_IMAGE_DIR "${TS_FIRMWARE_CROSS_BINARY_DIR}/images")
message(STATUS "Firmware cross build: ${TS_ARM_GXX} -> ${TS_FIRMWARE_IMAGE_DIR}")

ExternalProject_Add(ts_firmware_cross
  SOURCE_DIR "${CMAKE_CURRENT_LIST_DIR}"
  BINARY_DIR "${TS_FIRMWARE_CROSS_BINARY_DIR}"
  CMAKE_GENERATOR "${CMAKE_GENERATOR}"
  CMAKE_ARGS
    "-DCMAKE_TOOLCHAIN_FILE=${CMAKE_SOURCE_DIR}/cmake/toolchains/arm-none-eabi.cmake"
    "-DCMAKE_BUILD_TYPE=${TS_FIRMWARE_BUILD_TYPE}"
    "-DTS_WARNINGS_AS_ERRORS=${TS_WARNINGS_AS_ERRORS}"
    "-DTS_FIRMWARE_IMAGE_DIR=${TS_FIRMWARE_IMAGE_DIR}"
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS
    "${TS_FIRMWARE_IMAGE_DIR}/robot-k64f.elf"
    "${TS_FIRMWARE_IMAGE_DIR}/bridge-k64f.elf")
