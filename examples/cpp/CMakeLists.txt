# Builds the example against an installed dde package, as your own project would:
#   cmake --install build --prefix ~/dde                 # in the tracker's source tree
#   cmake -S examples/cpp -B /tmp/example -DCMAKE_PREFIX_PATH=~/dde && cmake --build /tmp/example
#   /tmp/example/track_video clip.mp4 > weights.csv     # track_video CLIP [MAX_FRAMES [GRAPH]]
cmake_minimum_required(VERSION 3.16)
project(dde_cpp_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(dde REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core videoio)  # the example's own video decoding
add_executable(track_video track_video.cpp)
target_link_libraries(track_video PRIVATE dde::dde ${OpenCV_LIBS})
