# The wire types: what flows between nodes (video frames, face detections and search
# requests, tracked faces with the tracker's state, shape vectors and fits, representative
# frames and calibrations). Every module that passes them depends on this floor; it depends
# only on the framework's packets and the face model's geometry.
dde_module(types SOURCES video_frame.cpp finite_face.cpp LINK dde_framework dde_face_model Eigen3::Eigen ${OpenCV_LIBS})
