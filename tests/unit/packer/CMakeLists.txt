# The pack writer: round trips through the player's reader, atomic replacement, input checks.
signcom_test(NAME test_pack_writer SOURCES test_pack_writer.cpp
  LIBS signcom::packer signcom::pack signcom::core)
target_include_directories(test_pack_writer PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/pack)

# Test-only generator of tests/data/pack/golden-v1.scpk and golden-v2.scpk (run by hand; see
# tests/data/PROVENANCE.md):
#   build/<dir>/tests/unit/packer/make_golden_pack tests/data/pack/golden-v2.scpk 2
add_executable(make_golden_pack make_golden_pack.cpp)
target_link_libraries(make_golden_pack PRIVATE signcom::packer signcom::pack signcom::core)
target_include_directories(make_golden_pack PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/pack)
signcom_warnings(make_golden_pack)
# Whole packs of pirouette.bvh, the sample take01 and the lexicon's four pose-imported DSGS signs
# (solved at run time from assets/lexicon/sgg): padding, file ratio against raw28, max error.
signcom_test(NAME test_pack_clips SOURCES test_pack_clips.cpp
  LIBS signcom::packer signcom::pack signcom::import signcom::posesolve signcom::synth signcom::core)
