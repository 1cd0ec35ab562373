# The `dde` tool's own code (tools/dde): `dde compare --reference`'s reading and scoring of
# MediaPipe FaceLandmarker output, on synthetic files written at test time.
find_package(ZLIB REQUIRED)
dde_test(reference_compare_tests
  SOURCES reference_compare_test.cpp
  LINK dde_reference_compare ZLIB::ZLIB ${OpenCV_LIBS}
  LABELS tools
  TIMEOUT 60)
add_dependencies(reference_compare_tests dde)

# `dde label`'s teacher labels: the mesh map, region errors, combination, recipe and pool files.
dde_test(teacher_labels_tests
  SOURCES teacher_labels_test.cpp
  LINK dde_mediapipe
  LABELS tools
  TIMEOUT 60)
