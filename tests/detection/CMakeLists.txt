dde_test(detection_test SOURCES face_detector_test.cpp MODULES dde_detection dde_dataset LINK dde_framework TIMEOUT 120)
