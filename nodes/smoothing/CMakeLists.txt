# Smoothing of the tracked faces: the One Euro filter and its graph node (OneEuroFilter).
dde_module(smoothing
  SOURCES face_smoother.cpp smoothing_nodes.cpp
  LINK dde_types dde_framework Eigen3::Eigen)
