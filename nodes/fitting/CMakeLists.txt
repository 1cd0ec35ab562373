# Fitting DDE unknowns (f, u; e, R, t, D) to 2D landmarks (paper §4.1), the fit cache the
# regressor's trainer reads, the statistics/contact sheet of `dde fit`, and expression transfer
# (new training faces: a fitted photo warped through its 3D face to another expression).
dde_module(fitting
  SOURCES fitting.cpp fit_cache.cpp fit_report.cpp expression_synthesis.cpp
  LINK dde_types dde_face_model dde_dataset dde_framework Eigen3::Eigen ${OpenCV_LIBS})
