signcom_test(NAME test_anim_jobs SOURCES test_anim_jobs.cpp LIBS signcom::anim signcom::synth)
signcom_test(NAME test_timeline SOURCES test_timeline.cpp LIBS signcom::anim signcom::synth)
signcom_test(NAME test_anim_noalloc SOURCES test_anim_noalloc.cpp LIBS signcom::anim signcom::synth)
