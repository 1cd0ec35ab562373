# The C example, built against an installed dde (cmake --install build --prefix P):
#   cmake -S examples/c -B build-example -DCMAKE_PREFIX_PATH=P && cmake --build build-example
cmake_minimum_required(VERSION 3.16)
project(dde_c_example LANGUAGES C)

find_package(dde REQUIRED)

add_executable(track_frames track_frames.c)
set_target_properties(track_frames PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(track_frames PRIVATE dde::dde)
