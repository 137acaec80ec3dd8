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
# The programs that link Draco (through signcom::pack / signcom::packer) and glTF code import no
# `tinygltf::` symbol: libdraco.so exports a clashing copy of tinygltf under those names.
if(TARGET signcom-dbtool)
  set(_gltf_programs $<TARGET_FILE:signcom-dbtool>)
  foreach(_p signcom-render-check signcom-player)
    if(TARGET ${_p})
      list(APPEND _gltf_programs $<TARGET_FILE:${_p}>)
    endif()
  endforeach()
  list(JOIN _gltf_programs "|" _gltf_programs_arg)
  add_test(NAME NoTinygltfSymbolsImported
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DPROGRAMS=${_gltf_programs_arg}"
            -DREQUIRE_DEFINED=$<TARGET_FILE:signcom-dbtool>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_tinygltf_symbols.cmake)
  set_tests_properties(NoTinygltfSymbolsImported PROPERTIES TIMEOUT 120)
endif()
