# One test program per importer; each is added once its source exists.
foreach(_t bvh c3d eaf pose)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.cpp)
    signcom_test(NAME test_${_t} SOURCES test_${_t}.cpp LIBS signcom::import)
  endif()
endforeach()

# `signcom-dbtool inspect --json` on every committed .pose file against the independent reader
# pose-format (tests/python/pose_compare.py, test venv from scripts/test-python-env.sh).
set(SIGNCOM_PYTHON ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python)
if(TARGET signcom-dbtool)
  add_test(NAME test_pose_python_oracle
    COMMAND ${SIGNCOM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/python/pose_compare.py
            $<TARGET_FILE:signcom-dbtool> ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_pose_python_oracle PROPERTIES TIMEOUT 300)
endif()
