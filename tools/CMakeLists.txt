# The `dde` command line: one executable, one source file per sub-command
# (tools/dde/cmd_*.cpp), each registering itself with DDE_COMMAND.
file(GLOB DDE_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dde/*.cpp)
add_executable(dde ${DDE_TOOL_SOURCES})
set_target_properties(dde PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(dde PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(dde PRIVATE DDE_VERSION="${PROJECT_VERSION}")
target_link_libraries(dde PRIVATE dde_framework)
get_property(all_modules GLOBAL PROPERTY DDE_MODULES)
dde_link_modules(dde ${all_modules})
