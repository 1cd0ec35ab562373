# The generic two-level boosted fern regressor (ESR) with triangle-indexed features, the 2D
# landmark regressor and the DDE shape-vector regressor built on it and their model files
# (their training: nodes/training); the tracker's regression stage nodes (DdeRegression,
# Cpr2dRegression).
dde_module(regression
  SOURCES triangle_features.cpp boosted_regressor.cpp landmark_model_2d.cpp dde_regressor.cpp regression_nodes.cpp
  LINK dde_types dde_framework dde_face_model dde_fitting TBB::tbb Eigen3::Eigen ${OpenCV_LIBS})
