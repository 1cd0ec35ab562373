# Post-processing of the regressed shape vector (paper §4.3).
dde_module(postprocess SOURCES postprocessor.cpp LINK dde_face_model Eigen3::Eigen)
