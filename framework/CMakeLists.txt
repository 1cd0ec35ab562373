# The data-flow runtime. It knows nothing about faces.
add_library(dde_framework STATIC paths.cpp)
target_include_directories(dde_framework PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(dde_framework PRIVATE DDE_DEFAULT_DATA_DIR="${DDE_DEFAULT_DATA_DIR}")
target_link_libraries(dde_framework PUBLIC TBB::tbb yaml-cpp spdlog::spdlog)
