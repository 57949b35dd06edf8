# FRDM-K64F board backend (MK64FN1M0VLL12) and its images, built by the firmware cross project
# (firmware/cross): robot-k64f.elf and bridge-k64f.elf with their .map files. docs/firmware.md has
# the pins, the clock tree and what only the board can test.
add_library(ts_fw_k64f STATIC
  src/system.cpp
  src/pit_clock.cpp
  src/uart0_serial.cpp
  src/spi.cpp
  src/nrf24_sequencer.cpp
  src/nrf24_radio.cpp
  src/ftm_encoders.cpp
  src/ftm_motor_driver.cpp
)
target_include_directories(ts_fw_k64f PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ts_fw_k64f PUBLIC ts_fw_hal ts_fw_runtime PRIVATE ts_fw_float_only)
ts_set_warnings(ts_fw_k64f)

# The vector table and the flash configuration field are referenced by nothing but the linker
# script, so they are an object library (always linked; an archive member would never be pulled in).
add_library(ts_fw_k64f_vectors OBJECT src/vectors.cpp)
target_link_libraries(ts_fw_k64f_vectors PRIVATE ts_fw_k64f ts_fw_float_only)
ts_set_warnings(ts_fw_k64f_vectors)

# The mains include the shared headers (core, link), which hold deliberate double code: no
# -fsingle-precision-constant for them (cmake/toolchains/arm-none-eabi.cmake).
ts_firmware_image(robot-k64f
  LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/k64f.ld
  SOURCES src/robot_main.cpp
  LIBRARIES ts_fw_robot ts_fw_k64f ts_fw_k64f_vectors)

ts_firmware_image(bridge-k64f
  LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/k64f.ld
  SOURCES src/bridge_main.cpp
  LIBRARIES ts_fw_bridge ts_fw_k64f ts_fw_k64f_vectors)

# heap-probe-k64f: a deliberately wrong image (it calls malloc and operator new) that must not link;
# the test firmware_cross.no_heap_link_rule builds it on purpose. Not part of the normal build.
ts_firmware_image(heap-probe-k64f
  LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/k64f.ld
  SOURCES ${TS_SOURCE_ROOT}/tests/firmware_cross/heap_probe.cpp
  LIBRARIES ts_fw_k64f ts_fw_k64f_vectors)
set_target_properties(heap-probe-k64f PROPERTIES EXCLUDE_FROM_ALL TRUE)
