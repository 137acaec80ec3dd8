# signcom::face: section parsing (frozen bytes, truncation, mutations), conditioning, the kernel
# loop and the evaluator. The face rig (synth) provides marker sites; facetrain the section writer.
signcom_test(NAME test_face_section SOURCES test_face_section.cpp LIBS signcom::face signcom::facetrain signcom::synth)
signcom_test(NAME test_face_evaluator SOURCES test_face_evaluator.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS signcom::face signcom::synth)
