# The shipped graphs, and end-to-end tests on the sample clips (they need the committed
# models/cpr2d.bin and the face model that tools/setup.sh builds).
dde_test(graphs_test SOURCES graphs_test.cpp
  MODULES dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation dde_recording dde_output dde_visualization dde_smoothing dde_app
  LINK dde_framework TIMEOUT 60)
dde_test(tracking_test SOURCES video_graph_test.cpp
  MODULES dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation dde_recording dde_output dde_visualization dde_smoothing
  LINK dde_framework dde_training dde_reference_compare yaml-cpp ${OpenCV_LIBS} LABELS no_sanitizer TIMEOUT 900)
dde_test(multi_user_test SOURCES multi_user_test.cpp
  MODULES dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation dde_recording dde_visualization dde_smoothing
  LINK dde_framework yaml-cpp ${OpenCV_LIBS} LABELS tsan TIMEOUT 600)
dde_benchmark(tracking_bench SOURCES tracking_bench.cpp
  MODULES dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation dde_recording dde_smoothing LINK dde_framework)
dde_test(recorded_outputs_test SOURCES recorded_outputs_test.cpp
  MODULES dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation dde_recording dde_output dde_visualization dde_smoothing
  LINK dde_framework yaml-cpp ${OpenCV_LIBS} TIMEOUT 300)
dde_test(new_user_test SOURCES new_user_test.cpp
  MODULES dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation dde_recording dde_output dde_visualization dde_smoothing
  LINK dde_framework yaml-cpp ${OpenCV_LIBS} LABELS no_sanitizer TIMEOUT 900)
dde_test(lost_track_test SOURCES lost_track_test.cpp
  MODULES dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation dde_recording dde_output dde_visualization dde_smoothing
  LINK dde_framework yaml-cpp ${OpenCV_LIBS} LABELS no_sanitizer TIMEOUT 600)
dde_test(slideshow_test SOURCES slideshow_test.cpp
  MODULES dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation dde_recording dde_output dde_visualization dde_smoothing dde_dataset
  LINK dde_framework dde_reference_compare ${OpenCV_LIBS} LABELS no_sanitizer TIMEOUT 600)
dde_test(stage_nodes_test SOURCES stage_nodes_test.cpp
  MODULES dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation LINK dde_framework dde_dataset ${OpenCV_LIBS} TIMEOUT 300)
