dde_test(recording_test SOURCES recording_test.cpp MODULES dde_recording LINK dde_framework yaml-cpp ${OpenCV_LIBS})
