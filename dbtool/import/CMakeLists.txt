# signcom::import: BVH, C3D and EAF readers (and the BVH writer used by `export` and `synth`).
file(GLOB _import_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
signcom_library(NAME import SOURCES ${_import_sources}
  PUBLIC_DEPS signcom::core
  PRIVATE_DEPS pugixml::pugixml)
