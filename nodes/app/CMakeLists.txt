# The embedding API's two ends of a graph (include/dde/tracker.h): AppSource brings a
# program's frames in, AppSink hands each frame's faces back.
dde_module(app
  SOURCES app_stream.cpp app_nodes.cpp
  LINK dde_types dde_framework ${OpenCV_LIBS})
