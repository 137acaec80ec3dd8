# signcom::face: section parsing (frozen bytes, truncation, mutations), conditioning, the kernel
# loop and the evaluator. The face rig (synth) provides marker sites; facetrain the section writer.
signcom_test(NAME test_face_section SOURCES test_face_section.cpp LIBS signcom::face signcom::facetrain signcom::synth)
signcom_test(NAME test_face_evaluator SOURCES test_face_evaluator.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS signcom::face signcom::synth)
# The face model as the frame's job (face_job.h): markers through the labels, blink, no allocation.
signcom_test(NAME test_face_job
  SOURCES test_face_job.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS signcom::face signcom::synth)
