# Tracking: the result types (face_track.h, shape_vector.h) and the tracker nodes.
dde_module(tracking
  SOURCES landmark_fit_tracker.cpp
  LINK dde_framework dde_capture dde_detection dde_regression dde_fitting dde_face_model)
