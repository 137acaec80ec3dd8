# signcom::synth: generators of the bundled sample corpus and default avatar (deterministic).
file(GLOB _synth_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
signcom_library(NAME synth SOURCES ${_synth_sources}
  PUBLIC_DEPS signcom::core signcom::import
  PRIVATE_DEPS signcom::gltf nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
