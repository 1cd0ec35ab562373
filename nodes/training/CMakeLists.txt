# Training and evaluation, for the command line only (dde train, dde eval): the boosted
# regressors' trainers with their config reader and checkpoints, the landmark error metrics
# and the optional dlib ERT peer. No node links it.
find_package(dlib QUIET)
set(training_sources regressor_trainer.cpp landmark_trainer_2d.cpp dde_trainer.cpp landmark_metrics.cpp image_augmentation.cpp training_synthesis.cpp)
set(training_links dde_regression dde_fitting dde_face_model dde_framework TBB::tbb yaml-cpp Eigen3::Eigen ${OpenCV_LIBS})
if(dlib_FOUND)
  message(STATUS "training: dlib ${dlib_VERSION} found, dde eval compares with dlib's ERT")
  dde_module(training SOURCES ${training_sources} dlib_peer.cpp LINK ${training_links} dlib::dlib)
else()
  message(STATUS "training: dlib not found, dde eval runs without the dlib peer")
  dde_module(training SOURCES ${training_sources} dlib_peer_unavailable.cpp LINK ${training_links})
endif()
