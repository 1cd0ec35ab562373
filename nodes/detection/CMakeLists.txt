# Face detection: YuNet (cv::FaceDetectorYN) and Viola-Jones (OpenCV Haar cascade).
dde_module(detection SOURCES face_detector.cpp face_detection_node.cpp LINK dde_types dde_regression dde_framework Eigen3::Eigen ${OpenCV_LIBS})
