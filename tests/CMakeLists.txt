# Every module's tests beside its target; each test executable links the library it tests.
add_subdirectory(support)  # fixtures shared by the test executables (ts::test_support)
add_subdirectory(core)
add_subdirectory(link)
add_subdirectory(firmware)
add_subdirectory(firmware_cross)  # the cross-built firmware images (issue 6)
add_subdirectory(station)
add_subdirectory(formats)
add_subdirectory(logs)
add_subdirectory(ui)
add_subdirectory(app)
add_subdirectory(packages)  # the Debian package check (scripts/check-packages.py)
add_subdirectory(firmware_emulated)  # the firmware in QEMU (mps2-an386) over a pty; the cycle budget
add_subdirectory(install)  # cmake --install into a DESTDIR, the installed executables run from elsewhere
# GUI (issue 5): plots, designer, main window; each directory appears with its part.
foreach(dir ui_plots ui_designer gui)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
