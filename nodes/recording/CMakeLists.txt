# Recorders of the tracking result.
dde_module(recording
  SOURCES jsonl.cpp line_file.cpp recording_nodes.cpp
  LINK dde_framework dde_face_model dde_capture ${OpenCV_LIBS})
