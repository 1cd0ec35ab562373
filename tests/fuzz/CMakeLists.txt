# Fuzzing (tools/fuzz.sh). With DDE_FUZZ=ON (a clang build whose CMAKE_CXX_FLAGS carry
# -fsanitize=fuzzer-no-link,address,undefined) one libFuzzer program per target; in every
# other build fuzz_regression_test, which replays each input under regressions/<target>/
# (the inputs the fuzzers once crashed on) through the same target functions.
set(fuzz_target_sources fuzz_graph.cpp fuzz_pts.cpp fuzz_face_model.cpp fuzz_landmark_model.cpp
  fuzz_pixel_format.cpp)
set(fuzz_libraries dde_framework dde_core dde_capture dde_dataset dde_face_model dde_regression)

if(DDE_FUZZ)
  # program name -> target function, source, what it links. The landmark model's three
  # sources are compiled in rather than the whole regression module (its nodes, fitting), which
  # keeps the fuzz tree's cold build short.
  set(regression_loader ${CMAKE_SOURCE_DIR}/nodes/regression/landmark_model_2d.cpp
    ${CMAKE_SOURCE_DIR}/nodes/regression/boosted_regressor.cpp ${CMAKE_SOURCE_DIR}/nodes/regression/triangle_features.cpp)
  add_executable(fuzz_graph_loader fuzz_graph.cpp scratch_file.cpp)
  target_compile_definitions(fuzz_graph_loader PRIVATE DDE_FUZZ_ENTRY=graphLoader)
  dde_link_modules(fuzz_graph_loader dde_framework dde_core dde_capture)
  add_executable(fuzz_pts_reader fuzz_pts.cpp scratch_file.cpp)
  target_compile_definitions(fuzz_pts_reader PRIVATE DDE_FUZZ_ENTRY=ptsReader)
  dde_link_modules(fuzz_pts_reader dde_framework dde_dataset)
  add_executable(fuzz_face_model fuzz_face_model.cpp scratch_file.cpp)
  target_compile_definitions(fuzz_face_model PRIVATE DDE_FUZZ_ENTRY=faceModel)
  dde_link_modules(fuzz_face_model dde_framework dde_face_model)
  add_executable(fuzz_landmark_model fuzz_landmark_model.cpp scratch_file.cpp ${regression_loader})
  target_compile_definitions(fuzz_landmark_model PRIVATE DDE_FUZZ_ENTRY=landmarkModel)
  target_link_libraries(fuzz_landmark_model PRIVATE dde_framework Eigen3::Eigen TBB::tbb ${OpenCV_LIBS})
  add_executable(fuzz_pixel_format fuzz_pixel_format.cpp scratch_file.cpp)
  target_compile_definitions(fuzz_pixel_format PRIVATE DDE_FUZZ_ENTRY=pixelFormat)
  dde_link_modules(fuzz_pixel_format dde_framework dde_capture)
  foreach(program fuzz_graph_loader fuzz_pts_reader fuzz_face_model fuzz_landmark_model fuzz_pixel_format)
    target_include_directories(${program} PRIVATE ${CMAKE_SOURCE_DIR})
    target_link_options(${program} PRIVATE -fsanitize=fuzzer)
  endforeach()
  return()
endif()

dde_test(fuzz_regression_test SOURCES fuzz_regression_test.cpp ${fuzz_target_sources} scratch_file.cpp
  LINK ${fuzz_libraries} TIMEOUT 120)
