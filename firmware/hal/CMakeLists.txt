# ts_fw_hal: the board services the firmware applications see (header-only interfaces).
add_library(ts_fw_hal INTERFACE)
add_library(ts::fw_hal ALIAS ts_fw_hal)
target_include_directories(ts_fw_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(ts_fw_hal INTERFACE cxx_std_20)
