# The embedding API (include/dde/) as programs use it: the C++ Tracker on the sample clip,
# byte for byte against dde run; the C API (c/) and the Python module (python/); the
# installed package built against from outside the tree (install_test.sh).
dde_test(api_tests
  SOURCES tracker_test.cpp
  LINK dde_library ${OpenCV_LIBS}
  LABELS api
  TIMEOUT 300)
add_dependencies(api_tests dde)
target_compile_options(api_tests PRIVATE -Wno-missing-field-initializers)  # TrackerOptions{.params = ...}

# Tracker::track's time per frame and track_video's frames/s beside dde run's (docs/embedding.md).
dde_benchmark(api_bench SOURCES api_bench.cpp LINK dde_library ${OpenCV_LIBS})

foreach(part c python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

# Installs into a temporary prefix and builds examples/cpp against it (~1 min). Not under the
# sanitizers: an instrumented libdde needs its runtime linked into every program using it.
add_test(NAME api_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(api_install PROPERTIES LABELS "api;no_sanitizer" TIMEOUT 300)
