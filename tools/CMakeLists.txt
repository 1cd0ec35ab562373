# The `dde` command line: one executable, one source file per sub-command
# (tools/dde/cmd_*.cpp), each registering itself with DDE_COMMAND.
file(GLOB DDE_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dde/*.cpp)

# MediaPipe FaceLandmarker's CSV (plain or gzip) and the teacher labels made from it
# (`dde label`), a library of its own so tests/tools can use it.
find_package(ZLIB REQUIRED)
list(REMOVE_ITEM DDE_TOOL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/dde/mediapipe_csv.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/dde/teacher_labels.cpp ${CMAKE_CURRENT_SOURCE_DIR}/dde/reference_compare.cpp)
add_library(dde_mediapipe STATIC dde/mediapipe_csv.cpp dde/teacher_labels.cpp)
target_include_directories(dde_mediapipe PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(dde_mediapipe PUBLIC Eigen3::Eigen dde_dataset PRIVATE ZLIB::ZLIB yaml-cpp)

# `dde compare --reference`'s scoring of a peer tracker's output beside a recording.
add_library(dde_reference_compare STATIC dde/reference_compare.cpp)
target_include_directories(dde_reference_compare PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(dde_reference_compare PUBLIC Eigen3::Eigen dde_mediapipe PRIVATE yaml-cpp ${OpenCV_LIBS})

add_executable(dde ${DDE_TOOL_SOURCES})
set_target_properties(dde PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(dde PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(dde PRIVATE DDE_VERSION="${PROJECT_VERSION}")
target_link_libraries(dde PRIVATE dde_framework dde_mediapipe dde_reference_compare)
get_property(all_modules GLOBAL PROPERTY DDE_MODULES)
dde_link_modules(dde ${all_modules})

# A research tool: where the expression is lost on its way to the blendshapes (docs/expressions.md).
add_executable(expression_study ${CMAKE_CURRENT_SOURCE_DIR}/expression_study.cpp)
set_target_properties(expression_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(expression_study PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(expression_study PRIVATE dde_framework)
dde_link_modules(expression_study ${all_modules})
