# DEM adaptation (paper §5): representative-frame selection and the identity / focal-length
# optimisation that runs beside tracking.
dde_module(adaptation SOURCES keyframe_selector.cpp LINK Eigen3::Eigen)
