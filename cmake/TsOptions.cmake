# One place for TrackStation's build options and warning flags.
option(TS_BUILD_TESTS "Build the GoogleTest suites (registered with ctest)" ON)
option(TS_BUILD_BENCHMARKS "Build the Google Benchmark executables (not run by ctest)" ON)
option(TS_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TS_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI)" OFF)
option(TS_BUILD_FIRMWARE "Cross-build the Cortex-M4F firmware images (needs the arm-none-eabi toolchain)" ON)
set(TS_FIRMWARE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type of the firmware cross build")

find_program(TS_CCACHE ccache)
if(TS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${TS_CCACHE}")
endif()

if(TS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# ts_set_warnings(target): the project's warning flags on one target.
function(ts_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  # GCC 12 at -O3 reports a false -Wrestrict inside std::string concatenation (GCC bug 105329).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(TS_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
