# signcom_add_subdirectories(a b c): adds each subdirectory that has a CMakeLists.txt.
# Libraries are added in the order given, which follows the direction of dependencies.
macro(signcom_add_subdirectories)
  foreach(_dir ${ARGN})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/CMakeLists.txt)
      add_subdirectory(${_dir})
    endif()
  endforeach()
endmacro()
