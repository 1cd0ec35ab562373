# Visualisation: the avatar renderer (a small CPU rasteriser), the overlay on camera frames and
# the preview window (highgui, from a thread of its own).
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio highgui)
find_package(Threads REQUIRED)
dde_module(visualization
  SOURCES posed_mesh.cpp rasterizer.cpp avatar_renderer.cpp overlay_drawer.cpp preview_window.cpp visualization_nodes.cpp preview_node.cpp
  LINK dde_types dde_framework dde_face_model spdlog::spdlog Threads::Threads ${OpenCV_LIBS})
