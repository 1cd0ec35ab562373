# Helpers shared by the module CMakeLists files.
include(GoogleTest)

# Adds every direct sub-folder of DIR that has a CMakeLists.txt, in name order.
function(dde_add_subdirectories dir)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${dir}
       ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${child}/CMakeLists.txt)
      add_subdirectory(${dir}/${child})
    endif()
  endforeach()
endfunction()

# dde_module(NAME SOURCES ... [LINK ...])
# A node module: a static library named dde_<NAME>. Its nodes register themselves by
# static initialisers, which a linker drops from a plain static library, so consumers
# link it with dde_link_modules() (whole archive). Every module is recorded in the global
# property DDE_MODULES so the `dde` tool links all of them.
function(dde_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK" ${ARGN})
  add_library(dde_${name} STATIC ${ARG_SOURCES})
  target_include_directories(dde_${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(dde_${name} PUBLIC ${ARG_LINK})
  set_property(GLOBAL APPEND PROPERTY DDE_MODULES dde_${name})
endfunction()

# Links modules (dde_<name> targets) into TARGET keeping every object file.
function(dde_link_modules target)
  foreach(module IN LISTS ARGN)
    target_link_libraries(${target} PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${module}>")
  endforeach()
endfunction()

# dde_test(NAME SOURCES ... [LINK ...] [MODULES ...] [LABELS ...] [TIMEOUT s])
# One GoogleTest executable registered with CTest (each test case its own CTest test).
function(dde_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LINK;MODULES;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${ARG_LINK})
  dde_link_modules(${name} ${ARG_MODULES})
  target_compile_definitions(${name} PRIVATE
    DDE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" DDE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
    DISCOVERY_TIMEOUT 60)
endfunction()

# dde_benchmark(NAME SOURCES ... [LINK ...] [MODULES ...]): a Google Benchmark program
# (built, not run by CTest).
function(dde_benchmark name)
  if(NOT DDE_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK;MODULES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARG_LINK})
  dde_link_modules(${name} ${ARG_MODULES})
  target_compile_definitions(${name} PRIVATE
    DDE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" DDE_BINARY_DIR="${CMAKE_BINARY_DIR}")
endfunction()
