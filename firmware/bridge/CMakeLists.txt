# ts_fw_bridge: the bridge application (serial <-> radio relay). Portable C++ on the HAL, built as
# for the Cortex-M4: no exceptions, no RTTI, no heap.
add_library(ts_fw_bridge STATIC
  src/bridge_app.cpp
)
add_library(ts::fw_bridge ALIAS ts_fw_bridge)
target_include_directories(ts_fw_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ts_fw_bridge PUBLIC ts::fw_hal ts::link_protocol)
target_compile_options(ts_fw_bridge PRIVATE -fno-exceptions -fno-rtti)
ts_set_warnings(ts_fw_bridge)
