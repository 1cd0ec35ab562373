# Track management, the tracker's stages around regression (paper Fig. 2): TrackStart carries
# the tracks into each frame and starts them from face boxes, TrackCheck ends lost tracks,
# gives each face its confidence, spots a new user and asks for face searches. The other
# stages live in their modules: FaceDetection (detection), DdeRegression / Cpr2dRegression
# (regression), PostProcessing (postprocess), EyeReading (eyes), FrameSelection (adaptation).
dde_module(tracking
  SOURCES track_start_node.cpp track_check_node.cpp
  LINK dde_types dde_framework dde_dataset dde_detection dde_regression dde_fitting dde_face_model dde_appearance)
