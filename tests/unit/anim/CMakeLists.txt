signcom_test(NAME test_anim_jobs SOURCES test_anim_jobs.cpp LIBS signcom::anim signcom::synth)
signcom_test(NAME test_timeline SOURCES test_timeline.cpp LIBS signcom::anim signcom::synth)
signcom_test(NAME test_anim_noalloc SOURCES test_anim_noalloc.cpp LIBS signcom::anim signcom::synth)
signcom_test(NAME test_script SOURCES test_script.cpp LIBS signcom::anim signcom::synth signcom::pack)
target_compile_definitions(test_script PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>")
add_dependencies(test_script signcom-dbtool)
# The counting operator new/delete of this test are visible to the optimiser next to their callers:
# g++ 12 then pairs malloc with the replaced delete and warns, wrongly (the pair is consistent).
target_compile_options(test_anim_noalloc PRIVATE -Wno-mismatched-new-delete)
