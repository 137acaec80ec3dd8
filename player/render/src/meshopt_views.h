#pragma once
// EXT_meshopt_compression with Debian's libmeshoptimizer, in two steps around tinygltf (which
// knows nothing of the extension and refuses the fallback buffers, which have no data):
//   1. plan_meshopt_views rewrites the file's JSON so tinygltf can parse it: the extension leaves
//      the bufferViews and extensionsUsed / extensionsRequired, and each fallback buffer (tagged
//      `fallback: true`, or without uri and holding compressed views) becomes a 1-byte data-URI
//      placeholder;
//   2. decode_meshopt_views then decodes each compressed view from the parsed model's buffers
//      into its fallback buffer, at the place the bufferView itself names (modes ATTRIBUTES,
//      TRIANGLES, INDICES; filters NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL).
// Views whose buffer has data of its own (a uri, or the GLB's BIN chunk) are read uncompressed.
// The decoded bytes go straight into tinygltf's buffer: nothing is copied.

#include <signcom/gltf/tiny_gltf.h>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::render::detail {

// One compressed bufferView: its stream and the elements it decodes to, and where they go.
struct CompressedView {
  enum class Mode : std::uint8_t { attributes, triangles, indices };
  enum class Filter : std::uint8_t { none, octahedral, quaternion, exponential };
  std::size_t view = 0;
  std::size_t src_buffer = 0;  // the buffer holding the stream
  std::size_t src_offset = 0;
  std::size_t src_length = 0;
  std::size_t stride = 0;
  std::size_t count = 0;
  Mode mode = Mode::attributes;
  Filter filter = Filter::none;
  std::size_t dst_buffer = 0;  // the fallback buffer the bufferView belongs to
  std::size_t dst_offset = 0;  // the bufferView's byteOffset in it (a multiple of 4)
};

// What plan_meshopt_views made: the file to give tinygltf and what decode_meshopt_views does.
struct MeshoptPlan {
  std::vector<std::uint8_t> file;  // GLB when the input was a GLB, else glTF JSON text
  std::vector<CompressedView> views;
  std::vector<std::pair<std::size_t, std::size_t>> fallback_sizes;  // (buffer, bytes to allocate)
};

// std::nullopt when the file does not name the extension, or when its container or JSON does not
// parse (tinygltf then reports that itself). Errors name `source` and the bufferView: bad_value (a
// missing or malformed field, a rule of the extension broken, a plain bufferView or the stream of
// a compressed one in a fallback buffer), mismatch (byteLength is not count * byteStride, or
// byteStride differs from the view's), out_of_bounds (a view outside its fallback buffer),
// decode (a view larger than 64 times its stream, the codec's largest ratio), unsupported (an
// image in a compressed view, a view's byteOffset not a multiple of 4). Fallback buffers are
// allocated only up to their last view, at most 64 times the compressed bytes plus padding.
Result<std::optional<MeshoptPlan>> plan_meshopt_views(std::span<const std::uint8_t> bytes,
                                                      const std::string& source);

// Decodes `plan`'s views from `model`'s buffers (as tinygltf parsed plan.file) into their
// fallback buffers. Errors name the bufferView: out_of_bounds (the stream lies outside its
// buffer), decode (meshoptimizer refuses the stream). Reads nothing outside the buffers.
Result<void> decode_meshopt_views(const MeshoptPlan& plan, tinygltf::Model& model, const std::string& source);

}  // namespace signcom::render::detail
