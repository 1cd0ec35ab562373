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

# Node modules. A node registers itself with a static initialiser (DDE_NODE), which a
# linker drops when it comes from a static library and nothing else refers to its object
# file. So dde_module() splits a module's sources: the files that contain DDE_NODE become an
# OBJECT library dde_<name>_nodes, linked straight into every program that links the module
# (dde_link_modules), and the rest a plain static library dde_<name>, which modules link
# between themselves. (Whole-archive linking breaks as soon as one module links another:
# CMake then repeats the archive on the link line and every symbol is defined twice.)

# $<LINK_LIBRARY:WHOLE_ARCHIVE,x> items become x: modules never need it.
function(dde_plain_items out)
  set(items)
  foreach(item IN LISTS ARGN)
    string(REGEX REPLACE "^\\$<LINK_LIBRARY:WHOLE_ARCHIVE,(.+)>$" "\\1" item "${item}")
    list(APPEND items "${item}")
  endforeach()
  set(${out} "${items}" PARENT_SCOPE)
endfunction()

# dde_module(NAME SOURCES ... [LINK ...])
# Module dde_<NAME>, recorded in the global property DDE_MODULES so the `dde` tool links all
# of them. LINK may name other modules.
function(dde_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK" ${ARGN})
  dde_plain_items(link ${ARG_LINK})
  set(library_sources)
  set(node_sources)
  foreach(source IN LISTS ARG_SOURCES)
    file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${source} registers REGEX "^[ \t]*DDE_NODE\\(")
    if(registers)
      list(APPEND node_sources ${source})
    else()
      list(APPEND library_sources ${source})
    endif()
  endforeach()
  if(library_sources)
    add_library(dde_${name} STATIC ${library_sources})
    target_include_directories(dde_${name} PUBLIC ${CMAKE_SOURCE_DIR})
    target_link_libraries(dde_${name} PUBLIC ${link})
  else()
    add_library(dde_${name} INTERFACE)
    target_include_directories(dde_${name} INTERFACE ${CMAKE_SOURCE_DIR})
    target_link_libraries(dde_${name} INTERFACE ${link})
  endif()
  if(node_sources)
    add_library(dde_${name}_nodes OBJECT ${node_sources})
    target_link_libraries(dde_${name}_nodes PUBLIC dde_${name})
  endif()
  set_property(GLOBAL APPEND PROPERTY DDE_MODULES dde_${name})
endfunction()

# Links modules (dde_<name> targets, with their nodes) and other libraries into TARGET.
function(dde_link_modules target)
  dde_plain_items(items ${ARGN})
  foreach(item IN LISTS items)
    if(TARGET ${item}_nodes)
      target_link_libraries(${target} PRIVATE ${item}_nodes)
    else()
      target_link_libraries(${target} PRIVATE ${item})
    endif()
  endforeach()
endfunction()

# dde_test(NAME SOURCES ... [LINK ...] [MODULES ...] [LABELS ...] [TIMEOUT s])
# One GoogleTest executable registered with CTest (each test case its own CTest test).
function(dde_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LINK;MODULES;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  dde_link_modules(${name} GTest::gtest_main ${ARG_LINK} ${ARG_MODULES})
  target_compile_definitions(${name} PRIVATE
    DDE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" DDE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    PROPERTIES TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
  # Labels are set once the tests are discovered, on the list discovery records: passed through
  # gtest_discover_tests' PROPERTIES, a second label is read as a property name and lost.
  if(ARG_LABELS)
    set(labels_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
    file(WRITE "${labels_file}"
         "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${ARG_LABELS}\")\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_file}")
  endif()
endfunction()

# dde_benchmark(NAME SOURCES ... [LINK ...] [MODULES ...]): a Google Benchmark program
# (built, not run by CTest).
function(dde_benchmark name)
  if(NOT DDE_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK;MODULES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  dde_link_modules(${name} benchmark::benchmark ${ARG_LINK} ${ARG_MODULES})
  target_compile_definitions(${name} PRIVATE
    DDE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" DDE_BINARY_DIR="${CMAKE_BINARY_DIR}")
endfunction()
