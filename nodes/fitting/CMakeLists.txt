# Fitting DDE unknowns (f, u; e, R, t, D) to 2D landmarks (paper §4.1), the fit cache the
# regressor's trainer reads, the statistics/contact sheet of `dde fit`, and new training faces
# made by warping a fitted photo through its 3D face: to another expression (expression
# transfer) or another head pose (3D face profiling).
dde_module(fitting
  SOURCES fitting.cpp fit_cache.cpp fit_report.cpp face_warp.cpp expression_synthesis.cpp pose_synthesis.cpp
  LINK dde_types dde_face_model dde_dataset dde_framework Eigen3::Eigen ${OpenCV_LIBS})
