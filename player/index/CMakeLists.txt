# signcom::index: the semantic index (gloss -> MotionIDs), its blob format and queries. Pure: no
# platform or GL header.
signcom_library(NAME index
  SOURCES src/gloss_index.cpp src/index_builder.cpp src/index_parse.cpp
  PUBLIC_DEPS signcom::core)
