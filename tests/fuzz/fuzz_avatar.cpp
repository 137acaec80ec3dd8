// libFuzzer target: a glTF 2.0 avatar (GLB, or JSON with embedded buffers) through
// signcom::render::load_avatar_from_memory, with small limits. Nothing may crash.
// Seeds: tests/data/gltf.

#include <cstddef>
#include <cstdint>
#include <span>

#include "signcom/render/avatar.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  signcom::render::AvatarLimits limits;
  limits.max_joints_per_skin = 256;
  limits.max_targets_per_mesh = 64;
  limits.max_vertices_per_primitive = 1u << 16;
  (void)signcom::render::load_avatar_from_memory(std::span<const std::uint8_t>(data, size), "fuzz.glb",
                                                 limits);
  return 0;
}
