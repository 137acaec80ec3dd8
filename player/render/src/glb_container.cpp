#include "glb_container.h"

#include <cassert>
#include <cstring>

namespace signcom::render::detail {
namespace {

constexpr std::uint32_t kChunkJson = 0x4E4F534Au;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942u;   // "BIN\0"

std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

void write_u32(std::uint8_t* p, std::size_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

bool is_glb(std::span<const std::uint8_t> bytes) {
  return bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
}

std::optional<GlbChunks> split_glb(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 20 || !is_glb(bytes)) return std::nullopt;
  const std::uint32_t json_length = read_u32(bytes.data() + 12);
  if (read_u32(bytes.data() + 16) != kChunkJson || json_length > bytes.size() - 20) return std::nullopt;
  GlbChunks out;
  out.json = std::string_view(reinterpret_cast<const char*>(bytes.data()) + 20, json_length);
  const std::size_t next = 20 + static_cast<std::size_t>(json_length);
  if (bytes.size() - next >= 8 && read_u32(bytes.data() + next + 4) == kChunkBin) {
    const std::uint32_t bin_length = read_u32(bytes.data() + next);
    if (bin_length > bytes.size() - next - 8) return std::nullopt;
    out.bin = bytes.subspan(next + 8, bin_length);
    out.has_bin = true;
  }
  return out;
}

std::vector<std::uint8_t> write_glb(std::string json, std::span<const std::uint8_t> bin_head,
                                    std::size_t bin_size, std::size_t& bin_start) {
  assert(bin_head.size() <= bin_size);
  while (json.size() % 4 != 0) json.push_back(' ');
  const std::size_t bin_chunk = align_up(bin_size, 4);
  const std::size_t total = 20 + json.size() + (bin_size > 0 ? 8 + bin_chunk : 0);
  std::vector<std::uint8_t> out(total);
  std::memcpy(out.data(), "glTF", 4);
  write_u32(out.data() + 4, 2);
  write_u32(out.data() + 8, total);
  write_u32(out.data() + 12, json.size());
  write_u32(out.data() + 16, kChunkJson);
  std::memcpy(out.data() + 20, json.data(), json.size());
  bin_start = 20 + json.size() + 8;
  if (bin_size > 0) {
    write_u32(out.data() + bin_start - 8, bin_chunk);
    write_u32(out.data() + bin_start - 4, kChunkBin);
    if (!bin_head.empty()) std::memcpy(out.data() + bin_start, bin_head.data(), bin_head.size());
  }
  return out;
}

}  // namespace signcom::render::detail
