file(GLOB _pack_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
signcom_library(NAME pack SOURCES ${_pack_sources}
  PUBLIC_DEPS signcom::core
  PRIVATE_DEPS draco::draco PkgConfig::XXHASH)
