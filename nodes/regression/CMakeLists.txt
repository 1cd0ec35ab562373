# The generic two-level boosted fern regressor (ESR) with triangle-indexed features, the 2D
# landmark regressor and the DDE shape-vector regressor built on it, their trainers and model
# files, the landmark error metrics and the optional dlib ERT peer used by `dde eval`.
find_package(dlib QUIET)
set(regression_sources
  triangle_features.cpp boosted_regressor.cpp regressor_trainer.cpp
  landmark_model_2d.cpp landmark_trainer_2d.cpp landmark_metrics.cpp
  dde_regressor.cpp dde_trainer.cpp)
if(dlib_FOUND)
  message(STATUS "regression: dlib ${dlib_VERSION} found, dde eval compares with dlib's ERT")
  dde_module(regression SOURCES ${regression_sources} dlib_peer.cpp
             LINK dde_framework dde_face_model dde_fitting TBB::tbb yaml-cpp Eigen3::Eigen ${OpenCV_LIBS} dlib::dlib)
else()
  message(STATUS "regression: dlib not found, dde eval runs without the dlib peer")
  dde_module(regression SOURCES ${regression_sources} dlib_peer_unavailable.cpp
             LINK dde_framework dde_face_model dde_fitting TBB::tbb yaml-cpp Eigen3::Eigen ${OpenCV_LIBS})
endif()
