file(GLOB _packer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
signcom_library(NAME packer SOURCES ${_packer_sources}
  PUBLIC_DEPS signcom::pack signcom::core
  PRIVATE_DEPS draco::draco PkgConfig::XXHASH)
