# The data-flow runtime. It knows nothing about faces.
add_library(dde_framework STATIC
  binary_io.cpp paths.cpp packet.cpp params.cpp text.cpp node.cpp graph_loader.cpp dot.cpp runtime.cpp stats.cpp progress.cpp
  testing/node_runner.cpp)
target_include_directories(dde_framework PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(dde_framework PRIVATE DDE_DEFAULT_DATA_DIR="${DDE_DEFAULT_DATA_DIR}" DDE_SOURCE_ROOT="${CMAKE_SOURCE_DIR}")
target_link_libraries(dde_framework PUBLIC TBB::tbb yaml-cpp spdlog::spdlog)

# The built-in generic node types (Counter, Sleep, Print, ...): a module like any other, so
# `dde` and tests link it whole-archive and its registrations survive static linking.
dde_module(core SOURCES core/core_nodes.cpp LINK dde_framework)

if(DDE_SANITIZE)
  # oneTBB 2021.8's flow graph headers downcast a task after destroying it
  # (graph_task::destruct_and_deallocate), which UBSan's vptr check flags inside TBB's own
  # code; only runtime.cpp instantiates those templates.
  set_source_files_properties(runtime.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=vptr")
endif()
