# The dynamic expression model from ICT-FaceKit: landmarks, silhouette contour, Jacobians.
dde_module(face_model
  SOURCES face_model.cpp ict_folder.cpp contour.cpp model_file.cpp landmarks.cpp arkit.cpp landmark_expressions.cpp landmark_offsets.cpp
  LINK dde_framework Eigen3::Eigen)
target_compile_definitions(dde_face_model PRIVATE
  DDE_FACE_MODEL_DEFAULT_PATH="${CMAKE_BINARY_DIR}/face_model.ddem")
