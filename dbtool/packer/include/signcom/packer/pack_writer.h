#pragma once
// Writing a .scpk pack (docs/pack-format.md). Fragments are cut per sequence x leaf body part x
// block of `fragment_frames` frames and encoded by encode_fragment. Version 2 (the default) stores
// the parts of one block back to back in one extent that is read with the fewest pages its size
// allows; version 1 stores every fragment on its own page. write_pack replaces its output atomically: a
// failed write leaves an existing pack as it was and no temporary file behind.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/core/motion.h"
#include "signcom/core/skeleton.h"
#include "signcom/packer/fragment_encoder.h"

namespace signcom::packer {

struct SequenceInput {
  std::string name;                 // unique within the pack, not empty
  const Motion* motion = nullptr;   // required; its skeleton has PackInput::skeleton's hierarchy
  const MarkerSet* face = nullptr;  // optional; same frame count and rate as the motion
};

struct PackInput {
  Skeleton skeleton;  // every joint's part is a leaf part with joints (not Face)
  std::vector<SequenceInput> sequences;
  std::vector<std::byte> index_section;  // signcom::index's blob, stored as given
  std::vector<std::byte> face_section;   // the face model's blob, stored as given (may be empty)
  CodecOptions codec;
  std::uint32_t fragment_frames = 128;  // frames per fragment (the last of a sequence may be shorter)
  std::string unit = "cm";              // length unit of offsets and translations
  std::uint32_t format_version = 2;     // 2, or 1 for readers that predate version 2
};

struct PackStats {
  std::uint64_t raw_bytes = 0;          // raw_motion_bytes + raw_face_bytes
  std::uint64_t raw_motion_bytes = 0;   // per frame: 12 (root position) + 16 per joint (float32 quaternion)
  std::uint64_t raw_face_bytes = 0;     // per frame: 12 per face marker
  std::uint64_t packed_bytes = 0;       // all fragment payloads
  std::uint64_t packed_face_bytes = 0;  // Face fragment payloads
  std::uint64_t padding_bytes = 0;      // zero bytes of the fragments section between payloads
  std::uint64_t metadata_bytes = 0;     // header and metadata sections, with their padding
  std::uint64_t file_bytes = 0;
  std::uint64_t fragments = 0;
  std::uint64_t sequences = 0;
  std::uint64_t frames = 0;  // all sequences
};

struct PackProgress {
  std::size_t fragments_done = 0;
  std::size_t fragments_total = 0;
  std::size_t sequence = 0;  // index of the sequence being encoded
};
// Called after each fragment; returning false cancels the write (ErrorCode::io, "cancelled").
using ProgressFn = std::function<bool(const PackProgress&)>;

// Writes "<out>.tmp-<pid>" in out's folder, fsyncs it, renames it over `out` and fsyncs the folder.
// On any error the temporary file is removed and an existing `out` is left untouched.
Result<PackStats> write_pack(const PackInput& input, const std::filesystem::path& out,
                             ProgressFn progress = {});

// The same pack in memory (for tests and tools that post-process it).
Result<std::vector<std::byte>> build_pack_bytes(const PackInput& input, PackStats* stats = nullptr);

}  // namespace signcom::packer
