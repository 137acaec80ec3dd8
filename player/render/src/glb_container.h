#pragma once
// The GLB container of binary glTF 2.0: a 12-byte header, a JSON chunk and an optional BIN chunk.
// The loader's pre-passes (draco_primitive.cpp, meshopt_views.cpp) read a file's JSON and BIN
// chunks with split_glb and write the rewritten file with write_glb.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace signcom::render::detail {

// Views into the bytes given to split_glb (they live as long as those bytes).
struct GlbChunks {
  std::string_view json;
  std::span<const std::uint8_t> bin;  // the BIN chunk's data, padding included; empty without one
  bool has_bin = false;
};

// True when `bytes` starts with the GLB magic "glTF".
bool is_glb(std::span<const std::uint8_t> bytes);

// The JSON and BIN chunks of a GLB; std::nullopt when the header or a chunk header is malformed
// or runs past the end (the callers then leave the file to tinygltf, which reports it). Chunks
// after the BIN chunk are ignored, as glTF 2.0 allows.
std::optional<GlbChunks> split_glb(std::span<const std::uint8_t> bytes);

// Rounds `n` up to a multiple of `alignment` (a power of two).
constexpr std::size_t align_up(std::size_t n, std::size_t alignment) {
  return (n + alignment - 1) & ~(alignment - 1);
}

// A GLB file (version 2) of `json` (padded with spaces to 4 bytes) and, when `bin_size` > 0, a BIN
// chunk of `bin_size` bytes (padded with zeros to 4) that starts with `bin_head` and is zero after
// it. `bin_start` receives the offset of the BIN chunk's data in the returned bytes (a multiple of
// 4), where the caller may write the rest of the chunk. Requires bin_head.size() <= bin_size and a
// total under 4 GiB (checked by the callers).
std::vector<std::uint8_t> write_glb(std::string json, std::span<const std::uint8_t> bin_head,
                                    std::size_t bin_size, std::size_t& bin_start);

}  // namespace signcom::render::detail
