# scripts/check-packages.py, the check that every Debian package a build or test uses is one
# scripts/install-deps.sh installs (scripts/test.sh runs it after the builds). Here it must catch the
# arm-none-eabi C++ library left out of the list: the firmware cross build of this tree read headers of
# libstdc++-arm-none-eabi-dev, which only libstdc++-arm-none-eabi-newlib pulls in.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
if(TS_FIRMWARE_CROSS_ENABLED)
  add_test(NAME packages.catches_missing_arm_cxx_library
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-packages.py
                   --drop libstdc++-arm-none-eabi-newlib ${CMAKE_BINARY_DIR})
  # It must fail, and say which package and why: exit 1 alone could be any error.
  set_tests_properties(packages.catches_missing_arm_cxx_library PROPERTIES
    PASS_REGULAR_EXPRESSION "package libstdc\\+\\+-arm-none-eabi-dev is used but install-deps.sh neither names it nor pulls it in .*a header the compiler read \\(build[^)]*firmware-cross\\)"
    TIMEOUT 120)
endif()
# The full list covers this build tree (the same check test.sh makes; here it also runs alone in ctest).
add_test(NAME packages.listed_cover_this_build
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-packages.py ${CMAKE_BINARY_DIR})
set_tests_properties(packages.listed_cover_this_build PROPERTIES TIMEOUT 120)
