# Post-processing of the regressed shape vector (paper §4.3).
dde_module(postprocess SOURCES postprocessor.cpp post_processing_node.cpp
  LINK dde_types dde_framework dde_face_model dde_eyes TBB::tbb Eigen3::Eigen)
