# Generator tests: C++ checks with our importers, Python checks with independent readers.
set(SIGNCOM_PYTHON ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python)
foreach(_t synth_corpus synth_avatar)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.cpp)
    signcom_test(NAME test_${_t} SOURCES test_${_t}.cpp LIBS signcom::synth signcom::import signcom::gltf)
  endif()
endforeach()
# Python oracle scripts: each test_<x>.py is run with the test-only virtual environment; its first
# argument is the build directory (where the C++ tests leave generated files).
file(GLOB _py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(_py ${_py_tests})
  get_filename_component(_name ${_py} NAME_WE)
  add_test(NAME py_${_name} COMMAND ${SIGNCOM_PYTHON} ${_py} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(py_${_name} PROPERTIES TIMEOUT 300)
endforeach()
