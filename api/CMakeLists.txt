# The embedding API (include/dde/): libdde, one shared library with every node module inside
# (so their registrations are kept), the C++ API (tracker.cpp) and the C API (c_api.cpp) over
# it; the Python module (python/) links it too.
get_property(all_modules GLOBAL PROPERTY DDE_MODULES)
add_library(dde_library SHARED tracker.cpp c_api.cpp)
add_library(dde::dde ALIAS dde_library)
set_target_properties(dde_library PROPERTIES
  OUTPUT_NAME dde
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(dde_library
  PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(dde_library PRIVATE DDE_VERSION="${PROJECT_VERSION}")
target_link_libraries(dde_library PRIVATE dde_framework)
dde_link_modules(dde_library ${all_modules})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/python/CMakeLists.txt)
  add_subdirectory(python)
endif()

# The installed package: `cmake --install build --prefix P` puts the headers in P/include/dde,
# libdde and the dde command in P/lib and P/bin, the models, graphs and face model in
# P/share/dde (where an installed libdde looks: framework/paths.h), and find_package(dde)'s
# files and dde.pc for pkg-config in P/lib/cmake/dde and P/lib/pkgconfig.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
target_compile_features(dde_library INTERFACE cxx_std_17)
set_target_properties(dde_library PROPERTIES EXPORT_NAME dde INSTALL_RPATH "")
install(TARGETS dde_library EXPORT ddeTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/dde DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS dde RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(DDE_SHARE ${CMAKE_INSTALL_DATADIR}/dde)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/graphs DESTINATION ${DDE_SHARE} FILES_MATCHING PATTERN "*.yaml" PATTERN "*.md")
install(DIRECTORY ${CMAKE_SOURCE_DIR}/models DESTINATION ${DDE_SHARE} FILES_MATCHING PATTERN "*.bin" PATTERN "*.md")
# Made by tools/setup.sh (`dde model build`) from ICT-FaceKit; OPTIONAL for a bare build.
install(FILES ${CMAKE_BINARY_DIR}/face_model.ddem DESTINATION ${DDE_SHARE} OPTIONAL)

set(DDE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dde)
install(EXPORT ddeTargets NAMESPACE dde:: DESTINATION ${DDE_CMAKE_DIR})
configure_package_config_file(ddeConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/ddeConfig.cmake INSTALL_DESTINATION ${DDE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ddeConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ddeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/ddeConfigVersion.cmake DESTINATION ${DDE_CMAKE_DIR})
file(RELATIVE_PATH DDE_PC_TO_PREFIX /root/${CMAKE_INSTALL_LIBDIR}/pkgconfig /root)
configure_file(dde.pc.in ${CMAKE_CURRENT_BINARY_DIR}/dde.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dde.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
