# The pack reader: the committed golden pack, damage and truncation of every byte and page.
signcom_test(NAME test_pack_reader SOURCES test_pack_reader.cpp LIBS signcom::pack signcom::core
  signcom::packer)  # packer only for rotation_precision_from_skeleton (tolerances)

# The golden pack through an independent Python reader written from docs/pack-format.md.
set(SIGNCOM_PYTHON ${PROJECT_SOURCE_DIR}/build/pyenv/bin/python)
add_test(NAME test_pack_python_oracle
  COMMAND ${SIGNCOM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/read_pack.py
          ${PROJECT_SOURCE_DIR}/tests/data/pack/golden-v1.scpk --expect-golden --expect-version 1)
add_test(NAME test_pack_python_oracle_v2
  COMMAND ${SIGNCOM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/read_pack.py
          ${PROJECT_SOURCE_DIR}/tests/data/pack/golden-v2.scpk --expect-golden --expect-version 2)

# Fragment records with a wrong offset or size: per-fragment damage, the rest of the pack plays.
signcom_test(NAME test_pack_damaged_records SOURCES test_pack_damaged_records.cpp LIBS signcom::pack signcom::core
  PkgConfig::XXHASH)
# Version 2's block extents: a wrong part or block record damages that fragment or that block.
signcom_test(NAME test_pack_damaged_blocks SOURCES test_pack_damaged_blocks.cpp
  LIBS signcom::pack signcom::packer signcom::core PkgConfig::XXHASH)
# format's record layouts: each record kind of the golden packs read through the table and by the
# literal offsets of docs/pack-format.md.
signcom_test(NAME test_pack_layout SOURCES test_pack_layout.cpp LIBS signcom::pack signcom::core)
# A frame range of a fragment decodes bit for bit as the whole fragment's decode of those frames.
signcom_test(NAME test_pack_frames SOURCES test_pack_frames.cpp
  LIBS signcom::pack signcom::packer signcom::import signcom::core)
