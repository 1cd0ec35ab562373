# Fuzzing (tools/fuzz.sh). With DDE_FUZZ=ON (a clang build whose CMAKE_CXX_FLAGS carry
# -fsanitize=fuzzer-no-link,address,undefined) one libFuzzer program per target; in every
# other build fuzz_regression_test, which replays each input under regressions/<target>/
# (the inputs the fuzzers once crashed on) through the same target functions.
set(fuzz_target_sources fuzz_graph.cpp fuzz_pts.cpp fuzz_face_model.cpp fuzz_landmark_model.cpp
  fuzz_pixel_format.cpp)
set(fuzz_libraries dde_framework dde_core dde_capture dde_dataset dde_face_model dde_regression)

if(DDE_FUZZ)
  # program name -> target function, source
  set(fuzzers
    "fuzz_graph_loader graphLoader fuzz_graph.cpp"
    "fuzz_pts_reader ptsReader fuzz_pts.cpp"
    "fuzz_face_model faceModel fuzz_face_model.cpp"
    "fuzz_landmark_model landmarkModel fuzz_landmark_model.cpp"
    "fuzz_pixel_format pixelFormat fuzz_pixel_format.cpp")
  foreach(entry IN LISTS fuzzers)
    separate_arguments(entry)
    list(GET entry 0 program)
    list(GET entry 1 function)
    list(GET entry 2 source)
    add_executable(${program} ${source} scratch_file.cpp)
    target_compile_definitions(${program} PRIVATE DDE_FUZZ_ENTRY=${function})
    target_link_options(${program} PRIVATE -fsanitize=fuzzer)
    dde_link_modules(${program} ${fuzz_libraries})
  endforeach()
  return()
endif()

dde_test(fuzz_regression_test SOURCES fuzz_regression_test.cpp ${fuzz_target_sources} scratch_file.cpp
  LINK ${fuzz_libraries} TIMEOUT 120)
