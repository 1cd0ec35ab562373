# DEM adaptation (paper §5): representative-frame selection and the identity / focal-length
# optimisation that runs beside tracking, and the asynchronous DemAdaptation node.
dde_module(adaptation SOURCES keyframe_selector.cpp dem_adapter.cpp dem_adaptation_node.cpp frame_selection_node.cpp
           LINK dde_types dde_framework dde_fitting dde_face_model Eigen3::Eigen spdlog::spdlog)
