# The streamer: sampling against direct decodes, prefetch and underruns, LRU and pins, damage,
# shutdown, no allocation on the frame thread (a counting operator new in this binary).
signcom_test(NAME test_streamer SOURCES test_streamer.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp
  LIBS signcom::stream signcom::packer signcom::pack signcom::core PkgConfig::XXHASH)
target_include_directories(test_streamer PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/pack)
