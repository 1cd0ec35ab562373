# Gaze (issue #16): the pupil of each eye from the frame and the eye landmarks, the eyeball's
# rotation from the pupil, the head pose and an eyeball model, and ARKit's eyeLook* weights;
# the lid opening from the eye's pixels (eyeBlink); the mouth's landmarks from its pixels.
dde_module(eyes
  SOURCES pupil.cpp gaze.cpp eyelid.cpp mouth_shape.cpp eye_reading_node.cpp
  LINK dde_types dde_framework dde_appearance dde_face_model Eigen3::Eigen ${OpenCV_LIBS})
