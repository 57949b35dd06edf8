# Every module's tests beside its target; each test executable links the library it tests.
add_subdirectory(core)
add_subdirectory(link)
add_subdirectory(firmware)
add_subdirectory(station)
add_subdirectory(formats)
add_subdirectory(logs)
add_subdirectory(ui)
add_subdirectory(app)
