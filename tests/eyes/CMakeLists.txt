# Gaze: the pupil locator, the eyeball model and the eyeLook weights (nodes/eyes).
find_package(ZLIB REQUIRED)
dde_test(eyes_test SOURCES eyes_test.cpp MODULES dde_eyes dde_face_model
  LINK dde_framework ZLIB::ZLIB ${OpenCV_LIBS} TIMEOUT 120)
dde_benchmark(eyes_bench SOURCES eyes_bench.cpp MODULES dde_eyes dde_face_model
  LINK dde_framework ${OpenCV_LIBS} benchmark::benchmark_main)
# The evaluation against MediaPipe on the sample clips (a tool: see pupil_eval.cpp).
add_executable(pupil_eval pupil_eval.cpp)
dde_link_modules(pupil_eval dde_eyes dde_face_model dde_framework dde_reference_compare yaml-cpp ZLIB::ZLIB ${OpenCV_LIBS})
# The eye opening from the eye's pixels (nodes/eyes/eyelid.h).
dde_test(eyelid_test SOURCES eyelid_test.cpp MODULES dde_eyes dde_dataset
  LINK dde_framework ${OpenCV_LIBS} TIMEOUT 120)
# The mouth's landmarks from its pixels (nodes/eyes/mouth_shape.h).
dde_test(mouth_shape_test SOURCES mouth_shape_test.cpp MODULES dde_eyes dde_dataset
  LINK dde_framework ${OpenCV_LIBS} TIMEOUT 120)
