# Visualisation: the avatar renderer (a small CPU rasteriser) and the overlay on camera frames.
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio highgui)
dde_module(visualization
  SOURCES posed_mesh.cpp rasterizer.cpp avatar_renderer.cpp overlay_drawer.cpp visualization_nodes.cpp
  LINK dde_types dde_framework dde_face_model ${OpenCV_LIBS})
