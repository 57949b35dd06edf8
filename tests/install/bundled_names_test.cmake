# The build tree's trackstation finds the bundled files by name from any directory (the build mirrors
# the installed layout: build/share/trackstation); a file in the working directory comes first; a bare
# name that is neither is an error naming it.
cmake_minimum_required(VERSION 3.25)
include("${CMAKE_CURRENT_LIST_DIR}/common.cmake")

ts_make_temp_dir(cwd)
set(ENV{QT_QPA_PLATFORM} offscreen)
ts_run(WHAT "check paper_square" OUT out WORKING_DIRECTORY "${cwd}"
       COMMAND "${EXE}" check paper_square --profile paper_robot.json)
if(NOT out MATCHES "Paper square")
  message(FATAL_ERROR "check paper_square did not check the paper square:\n${out}")
endif()

# A file of that name in the working directory shadows the bundled one: here an empty, invalid one.
file(WRITE "${cwd}/paper_square" "")
execute_process(COMMAND "${EXE}" check paper_square WORKING_DIRECTORY "${cwd}" RESULT_VARIABLE rc
                ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "^trackstation check: paper_square: ")
  message(FATAL_ERROR "check of the local file paper_square: exit ${rc}, stderr '${err}'")
endif()

execute_process(COMMAND "${EXE}" simulate no_such_trajectory WORKING_DIRECTORY "${cwd}" RESULT_VARIABLE rc
                ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err STREQUAL "trackstation simulate: TRAJECTORY: no_such_trajectory: no such file\n")
  message(FATAL_ERROR "simulate no_such_trajectory: exit ${rc}, stderr '${err}'")
endif()
file(REMOVE_RECURSE "${cwd}")
