#pragma once
// Decoding whole frame ranges of a pack back into Motion and MarkerSet, for the offline tools
// (verify measures the codec's error with it, export writes BVH from it). The player streams
// fragments instead; this allocates freely.

#include <cstdint>

#include "signcom/core/motion.h"
#include "signcom/pack/pack_reader.h"

namespace signcom::tool {

struct DecodedRange {
  Motion motion;      // frames [frame_in, frame_out) of the sequence, every joint
  MarkerSet markers;  // empty labels when the sequence has no face markers
};

// Decodes every fragment that overlaps [frame_in, frame_out) of `sequence`; joints of parts without
// fragments keep the bind pose. Errors name the fragment (checksum, decode).
Result<DecodedRange> decode_range(const pack::PackReader& reader, std::uint32_t sequence,
                                  std::uint32_t frame_in, std::uint32_t frame_out);

}  // namespace signcom::tool
