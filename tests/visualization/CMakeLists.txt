# Visualisation: rasteriser depth test, avatar renders, overlay drawing, MP4 output.
dde_test(visualization_test SOURCES visualization_test.cpp MODULES dde_visualization LINK dde_framework TIMEOUT 120)
dde_benchmark(visualization_bench SOURCES visualization_bench.cpp MODULES dde_visualization LINK dde_framework benchmark::benchmark_main)
# The Preview window under X: graphs/webcam.yaml on the sample clip, closed by the test (an
# Xvfb of its own when $DISPLAY is unset; skipped without either). Labelled no_sanitizer: the
# ASan tree leaves it out (what it tests is the window and the stop, and Qt's memory is not ours).
find_package(X11 REQUIRED)
dde_test(preview_test SOURCES preview_test.cpp
  MODULES dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation dde_recording dde_output dde_visualization dde_smoothing
  LINK dde_framework yaml-cpp X11::X11 ${OpenCV_LIBS} LABELS display no_sanitizer TIMEOUT 120)
