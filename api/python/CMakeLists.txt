# The Python module `dde` (include/dde/tracker.h on NumPy): the pybind11 extension _dde over
# libdde, and the pure-Python package around it. Both land in ${CMAKE_BINARY_DIR}/python/dde/,
# so `PYTHONPATH=build/python python3 -c "import dde"` works from the build folder, and
# `cmake --install` puts them in the interpreter's dist-packages (DDE_PYTHON_INSTALL_DIR).
#
# Debian's packages: pybind11-dev, python3-dev (headers), python3-numpy (at run time only:
# pybind11's NumPy support needs no NumPy headers).

# The system interpreter, whose headers python3-dev installs: a pyenv shim first on PATH
# would otherwise be picked up, and a module built for it does not load in /usr/bin/python3.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "dde Python module: not built (needs python3-dev and pybind11-dev)")
  return()
endif()

# tests/api/python runs pytest with the interpreter the module is built for.
set(DDE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "The interpreter of the module dde")

include(GNUInstallDirs)

# Where `cmake --install build --prefix P` puts the package, relative to P. Debian's python3
# reads /usr/lib/python3/dist-packages (its own packages) and
# /usr/local/lib/python3.X/dist-packages (sysconfig's posix_local scheme: pip and local
# installs), so the default follows the prefix: lib/python3/dist-packages for /usr,
# lib/python3.X/dist-packages for /usr/local (CMake's default prefix) and any other prefix,
# where the interpreter does not look by itself: run it with PYTHONPATH=P/lib/python3.X/dist-packages.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(dde_python_default_dir lib/python3/dist-packages)
else()
  set(dde_python_default_dir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(DDE_PYTHON_INSTALL_DIR ${dde_python_default_dir} CACHE STRING
    "Folder of the Python package dde, relative to the install prefix")

set(package_dir ${CMAKE_BINARY_DIR}/python/dde)

# NO_EXTRAS: no LTO or strip of our own; the project's build type decides.
pybind11_add_module(_dde MODULE NO_EXTRAS module.cpp)
# Only the public API (include/dde/) and OpenCV for read_video(), which decodes as VideoFile does.
target_link_libraries(_dde PRIVATE dde::dde opencv_core opencv_imgproc opencv_videoio)
# The installed module finds the installed libdde through an $ORIGIN-relative RPATH (the build
# tree's module gets CMake's build RPATH to ${CMAKE_BINARY_DIR}).
file(RELATIVE_PATH module_to_lib /${DDE_PYTHON_INSTALL_DIR}/dde /${CMAKE_INSTALL_LIBDIR})
set_target_properties(_dde PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  INSTALL_RPATH "$ORIGIN/${module_to_lib}")

# The pure-Python files, copied next to the extension whenever they change.
set(python_files __init__.py __init__.pyi py.typed)
set(copied)
foreach(file IN LISTS python_files)
  add_custom_command(OUTPUT ${package_dir}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/dde/${file} ${package_dir}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dde/${file}
    COMMENT "Copying dde/${file} into ${package_dir}")
  list(APPEND copied ${package_dir}/${file})
endforeach()
add_custom_target(dde_python_files ALL DEPENDS ${copied})
add_dependencies(_dde dde_python_files)

install(TARGETS _dde LIBRARY DESTINATION ${DDE_PYTHON_INSTALL_DIR}/dde)
list(TRANSFORM python_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/dde/)
install(FILES ${python_files} DESTINATION ${DDE_PYTHON_INSTALL_DIR}/dde)
