# ts_fw_robot: the robot application. Portable C++ on the HAL, built as for the Cortex-M4: no
# exceptions, no RTTI, no heap after construction (the 80 KiB trajectory store is a member).
add_library(ts_fw_robot STATIC
  src/robot_app.cpp
)
add_library(ts::fw_robot ALIAS ts_fw_robot)
target_include_directories(ts_fw_robot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ts_fw_robot PUBLIC ts::fw_hal ts::link_protocol ts::core)
target_compile_options(ts_fw_robot PRIVATE -fno-exceptions -fno-rtti)
ts_set_warnings(ts_fw_robot)
