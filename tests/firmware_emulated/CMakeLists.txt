# The emulated board end to end: trackstation-mps2.elf (firmware/board/mps2, built by the firmware
# cross build) in QEMU's mps2-an386 with UART0 on a pty, driven by `trackstation run`, against
# `trackstation simulate --plant robot`; the image's options and its start without semihosting; and
# the cycle budget (scripts/cycle-budget.sh: instruction counts on the emulator, Cortex-M4 timings).
# The tests skip, saying why, when qemu-system-arm or the image is missing (scripts/install-deps.sh
# installs both toolchain and emulator, so CI runs them).
find_program(TS_QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)
if(TS_FIRMWARE_CROSS_ENABLED)
  set(TS_MPS2_ELF "${TS_FIRMWARE_IMAGE_DIR}/trackstation-mps2.elf")
  set(TS_MPS2_CYCLES_ELF "${TS_FIRMWARE_IMAGE_DIR}/trackstation-mps2-cycles.elf")
else()
  set(TS_MPS2_ELF "")
  set(TS_MPS2_CYCLES_ELF "")
endif()

add_executable(ts_firmware_emulated_tests
  main.cpp
  emulated_board_test.cpp
)
target_link_libraries(ts_firmware_emulated_tests PRIVATE ts::link_protocol ts::fw_hal ts::test_support Qt6::Core GTest::gtest)
target_compile_definitions(ts_firmware_emulated_tests PRIVATE
  TS_TRACKSTATION_EXE="$<TARGET_FILE:trackstation>"
  TS_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources"
  TS_QEMU_SYSTEM_ARM="${TS_QEMU_SYSTEM_ARM}"
  TS_MPS2_ELF="${TS_MPS2_ELF}")
add_dependencies(ts_firmware_emulated_tests trackstation)
if(TS_FIRMWARE_CROSS_ENABLED)
  add_dependencies(ts_firmware_emulated_tests ${TS_FIRMWARE_CROSS_TARGET})
endif()
ts_set_warnings(ts_firmware_emulated_tests)
# RUN_SERIAL: nothing else runs beside them under ctest --parallel. QEMU hands the emulated UART one
# byte per wake-up of its main loop; starved of CPU (measured at load 17 on 2 cores, with the cycle
# budget's instruction traces running beside it) the receive rate falls to ~2 kB/s, below what the
# station's upload needs (its 200 ms retransmit timer then floods the link and the upload fails).
gtest_discover_tests(ts_firmware_emulated_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE)

# The cycle budget as a test, its two targets: the outer control step (RobotApp::control_sample
# less its frames) under 2000 Cortex-M4 cycles (the bound, P = 3), and all control and link work of
# both applications at 100 Hz telemetry under 1 % of a 120 MHz core (the estimate, P = 2). Instruction
# counts on the emulator are deterministic, so this is not a timing test. The whole second of the
# report in docs/performance.md is traced (it holds the 1 Hz LinkStats and five robot heartbeats, which
# a shorter window would miss). Exit 77 (skipped) without qemu-system-arm, toolchain or image.
add_test(NAME firmware_emulated.cycle_budget
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/cycle-budget.sh --images "${TS_FIRMWARE_IMAGE_DIR}" --run-ms 1000
                 --check --max-percent 1)
set_tests_properties(firmware_emulated.cycle_budget PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
