# Outputs for avatars and animation tools: VMC/OSC streaming (liblo) and Live Link Face CSV.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
dde_module(output
  SOURCES vmc.cpp live_link_csv.cpp output_nodes.cpp
  LINK dde_types dde_framework dde_face_model dde_recording PkgConfig::LIBLO spdlog::spdlog Eigen3::Eigen)
