# signcom::facetrain: GP math, training on face-rig data, evaluation against the baselines, and
# the exact GP checked against scikit-learn.
signcom_test(NAME test_face_gp SOURCES test_face_gp.cpp LIBS signcom::facetrain)
signcom_test(NAME test_face_train SOURCES test_face_train.cpp LIBS signcom::facetrain signcom::synth TIMEOUT 600)

add_executable(face_gp_dump face_gp_dump.cpp)
target_link_libraries(face_gp_dump PRIVATE signcom::facetrain)
signcom_warnings(face_gp_dump)
set(SIGNCOM_PYTHON ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python)
add_test(NAME py_face_exact_gp
  COMMAND ${SIGNCOM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/python/face_exact_gp.py $<TARGET_FILE:face_gp_dump>)
