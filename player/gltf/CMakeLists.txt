# signcom::gltf: Debian's tinygltf (libtinygltf-dev's header), compiled here once under the private
# namespace signcom_tinygltf (include/signcom/gltf/tiny_gltf.h says why). Every library or test that
# reads or writes glTF links this target and includes <signcom/gltf/tiny_gltf.h>, never
# <tiny_gltf.h> or libtinygltf.so. No GL dependency: dbtool/synth uses it on any machine.
# stb_image / stb_image_write come from Debian's libstb (GLOBAL: render and its tests use it too).
pkg_check_modules(STB REQUIRED IMPORTED_TARGET GLOBAL stb)
signcom_library(NAME gltf
  SOURCES src/tinygltf_impl.cpp
  PRIVATE_DEPS PkgConfig::STB nlohmann_json::nlohmann_json)
