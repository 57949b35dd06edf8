# Every module's tests beside its target; each test executable links the library it tests.
add_subdirectory(support)  # fixtures shared by the test executables (ts::test_support)
add_subdirectory(layers)   # the include direction of docs/architecture.md
add_subdirectory(core)
add_subdirectory(link)
add_subdirectory(station_core)  # ts_station_core: no Qt, fake time
add_subdirectory(link_station)  # ts_link_station: Session adapter, SerialTransport
add_subdirectory(firmware)
add_subdirectory(firmware_cross)  # the cross-built firmware images (none with TS_BUILD_FIRMWARE=OFF)
add_subdirectory(formats)
add_subdirectory(logs)
add_subdirectory(station)  # ts_station: the simulated robot, the composition root, `trackstation run`
add_subdirectory(ui)
add_subdirectory(ui_plots)
add_subdirectory(ui_designer)
add_subdirectory(gui)
add_subdirectory(app)
add_subdirectory(packages)  # the Debian package check (scripts/check-packages.py)
add_subdirectory(firmware_emulated)  # the firmware in QEMU (mps2-an386) over a pty; the cycle budget
add_subdirectory(install)  # cmake --install into a DESTDIR, the installed executables run from elsewhere
