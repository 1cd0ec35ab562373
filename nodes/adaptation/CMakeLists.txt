# DEM adaptation (paper §5): representative-frame selection and the identity / focal-length
# optimisation that runs beside tracking.
dde_module(adaptation SOURCES keyframe_selector.cpp dem_adapter.cpp LINK dde_fitting dde_face_model Eigen3::Eigen)
