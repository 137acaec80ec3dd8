signcom_test(NAME test_anim_jobs SOURCES test_anim_jobs.cpp LIBS signcom::anim signcom::synth)
signcom_test(NAME test_timeline SOURCES test_timeline.cpp LIBS signcom::anim signcom::synth)
signcom_test(NAME test_anim_noalloc SOURCES test_anim_noalloc.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS signcom::anim signcom::synth)
signcom_test(NAME test_script SOURCES test_script.cpp LIBS signcom::anim signcom::synth signcom::pack)
target_compile_definitions(test_script PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>")
add_dependencies(test_script signcom-dbtool)
signcom_test(NAME test_gaze SOURCES test_gaze.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS signcom::anim signcom::synth)
