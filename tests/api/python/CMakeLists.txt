# The Python module dde (api/python/) under pytest: bad input and its exceptions, a real frame's
# result, track_video, and the same frames giving the same records through Python's track(),
# track_video, dde.run and `dde run`. Needs python3-pytest and python3-numpy.
if(NOT TARGET _dde)
  return()  # the module is not built (no python3-dev or pybind11-dev)
endif()
add_test(NAME python_module_tests
  COMMAND ${CMAKE_COMMAND} -E env
    PYTHONPATH=${CMAKE_BINARY_DIR}/python
    DDE_CLI=$<TARGET_FILE:dde>
    DDE_TEST_DEFAULT_DATA_DIR=${DDE_DEFAULT_DATA_DIR}
    ${DDE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
# Not under the sanitizers: an instrumented libdde cannot load into the uninstrumented python3.
set_tests_properties(python_module_tests PROPERTIES LABELS "python;no_sanitizer" TIMEOUT 300)
