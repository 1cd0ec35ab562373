# Gaze: the pupil locator, the eyeball model and the eyeLook weights (nodes/eyes).
# The evaluation against MediaPipe on the sample clips (a tool: see pupil_eval.cpp).
find_package(ZLIB REQUIRED)
add_executable(pupil_eval pupil_eval.cpp)
dde_link_modules(pupil_eval dde_eyes dde_face_model dde_framework yaml-cpp ZLIB::ZLIB ${OpenCV_LIBS})
