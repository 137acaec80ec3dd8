# One test program per importer; each is added once its source exists.
foreach(_t bvh c3d eaf)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.cpp)
    signcom_test(NAME test_${_t} SOURCES test_${_t}.cpp LIBS signcom::import)
  endif()
endforeach()
