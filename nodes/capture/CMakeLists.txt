# Capture: V4L2 webcams through the kernel API, pixel-format conversion.
dde_module(capture
  SOURCES pixel_format.cpp v4l2_camera.cpp capture_nodes.cpp
  LINK dde_types dde_framework Eigen3::Eigen ${OpenCV_LIBS})
