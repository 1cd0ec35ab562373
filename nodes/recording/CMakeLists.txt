# Recorders of the tracking result.
dde_module(recording
  SOURCES jsonl.cpp line_file.cpp recording_nodes.cpp
  LINK dde_types dde_framework dde_face_model spdlog::spdlog ${OpenCV_LIBS})
