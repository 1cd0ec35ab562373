# Viola-Jones face detection (OpenCV Haar cascade from Debian's opencv-data).
dde_module(detection SOURCES face_detector.cpp LINK Eigen3::Eigen ${OpenCV_LIBS})
