# Tracking: the result types (face_track.h, track_state.h, shape_vector.h, face_detections.h)
# and the tracker's stage nodes (paper Fig. 2): FaceDetection, TrackStart, DdeRegression or
# Cpr2dRegression, PostProcessing, TrackCheck, EyeReading, FrameSelection.
dde_module(tracking
  SOURCES face_detection_node.cpp track_start_node.cpp regression_nodes.cpp post_processing_node.cpp
          track_check_node.cpp eye_reading_node.cpp frame_selection_node.cpp
  LINK dde_framework dde_capture dde_detection dde_regression dde_fitting dde_face_model dde_postprocess
       dde_adaptation dde_eyes dde_appearance TBB::tbb)
