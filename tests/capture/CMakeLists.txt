dde_test(capture_test SOURCES capture_test.cpp capture_nodes_test.cpp
  MODULES dde_capture LINK dde_framework ${OpenCV_LIBS})
