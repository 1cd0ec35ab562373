# End-to-end tests on the sample clips (they need the committed models/cpr2d.bin and the face
# model that tools/setup.sh builds).
dde_test(tracking_test SOURCES video_graph_test.cpp
  MODULES dde_core dde_capture dde_tracking dde_recording
  LINK dde_framework yaml-cpp ${OpenCV_LIBS} TIMEOUT 600)
