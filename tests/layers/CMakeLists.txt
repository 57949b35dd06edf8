# The layering of docs/architecture.md on the sources' #include lines (no layer includes one above it;
# core, link/protocol, link/station/core and firmware/ include no Qt).
add_test(NAME layers.includes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.sh ${PROJECT_SOURCE_DIR})
