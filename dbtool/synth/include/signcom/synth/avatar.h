#pragma once
// `signcom-dbtool synth avatar OUT.glb`: the bundled default signer, a stylised figure with a
// friendly, solid build on the sample corpus skeleton (make_signer_skeleton), written as binary
// glTF 2.0 in metres (the skeleton's centimetres scaled by 0.01). See docs/avatar.md.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::synth {

struct SynthAvatarOptions {
  // Morph targets as sparse accessors (only the vertices a blendshape moves); false writes dense
  // accessors (a larger file, for readers without sparse support).
  bool sparse_morph_targets = true;
};

struct SynthAvatarReport {
  std::size_t joints = 0;  // skin joints == skeleton joints, in skeleton order
  std::size_t meshes = 0;  // skinned meshes (body, head, eyes, hair)
  std::size_t primitives = 0;
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::size_t morph_targets = 0;  // per head primitive, one per ARKit blendshape
  std::uintmax_t file_bytes = 0;
};

// The avatar as GLB bytes; identical bytes for identical options.
Result<std::vector<std::uint8_t>> build_sample_avatar_glb(const SynthAvatarOptions& options,
                                                          SynthAvatarReport* report = nullptr);

// Builds the avatar and writes it to `out_glb` (ErrorCode::io when the file cannot be written).
Result<SynthAvatarReport> write_sample_avatar(const std::filesystem::path& out_glb,
                                              const SynthAvatarOptions& options);

}  // namespace signcom::synth
