cmake_minimum_required(VERSION 3.25)
project(dde_tracker VERSION 0.1.0 LANGUAGES CXX)

# Real-time single-camera 3D face tracker (DDE, Cao et al. 2014). See README.md.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every module also goes into the shared library libdde (include/dde/, the embedding API).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(DDE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DDE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(DDE_FUZZ "Build the libFuzzer programs of tests/fuzz (clang; see tools/fuzz.sh)" OFF)
if(DDE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra $<$<COMPILE_LANGUAGE:CXX>:-Wno-deprecated-enum-enum-conversion>)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio objdetect calib3d)
find_package(GTest REQUIRED)
if(DDE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# The data the project reads but never copies (see ../shared/data/README.md);
# overridden at run time by $DDE_DATA_DIR.
set(DDE_DEFAULT_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Default data folder")

include(cmake/DdeModule.cmake)
enable_testing()

add_subdirectory(framework)
dde_add_subdirectories(nodes)
add_subdirectory(tools)
add_subdirectory(api)
dde_add_subdirectories(tests)
