# `cpack -G DEB` gives a package with the installed files under /usr and Depends on the shared
# libraries' packages (dpkg-shlibdeps) and the plots' font.
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/common.cmake")

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
ts_run(WHAT "cpack" WORKING_DIRECTORY "${BUILD_DIR}"
       COMMAND cpack -G DEB -B "${WORK}" --config "${BUILD_DIR}/CPackConfig.cmake")
file(GLOB debs "${WORK}/trackstation_${VERSION}_*.deb")
list(LENGTH debs n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "cpack made ${n} trackstation_${VERSION}_*.deb in ${WORK}")
endif()

ts_run(WHAT "dpkg-deb --field" OUT depends COMMAND "${DPKG_DEB}" --field ${debs} Depends)
# "libc6 (>= 2.34), libqt6core6 (>= 6.4.0), ..." as a list of package names.
string(REGEX REPLACE " *\\([^)]*\\)" "" names "${depends}")
string(REPLACE "," ";" names "${names}")
list(TRANSFORM names STRIP)
foreach(package libqt6widgets6 libqt6gui6 libqt6core6 libqt6serialport6 libqt6svg6 libqcustomplot2.1-qt6
                libstdc++6 libc6 fonts-dejavu-core)
  if(NOT package IN_LIST names)
    message(FATAL_ERROR "the package does not depend on ${package}: Depends: ${depends}")
  endif()
endforeach()
ts_run(WHAT "dpkg-deb --field" OUT name COMMAND "${DPKG_DEB}" --field ${debs} Package)
if(NOT name STREQUAL "trackstation\n")
  message(FATAL_ERROR "the package is called '${name}'")
endif()

ts_run(WHAT "dpkg-deb --contents" OUT listing COMMAND "${DPKG_DEB}" --contents ${debs})
ts_expected_install(expected)
foreach(path IN LISTS expected)
  string(FIND "${listing}" " ./usr/${path}\n" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the package has no /usr/${path}\n${listing}")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK}")
