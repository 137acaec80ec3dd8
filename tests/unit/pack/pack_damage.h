#pragma once
// Helpers for tests that damage a pack's fragment records the way only a writer could: with the
// metadata section checksums and the header checksum recomputed afterwards (docs/pack-format.md).
// The test links PkgConfig::XXHASH.

#include <xxhash.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "signcom/pack/pack_format.h"

namespace signcom::test {

// Recomputes the checksums of the metadata sections (1-5), then the header checksum.
inline void fix_checksums(std::vector<std::byte>& b) {
  for (std::size_t i = 0; i + 1 < pack::format::kSectionCount; ++i) {
    const std::size_t at = pack::format::kHeaderFixedSize + i * pack::format::kDirectoryEntrySize;
    const auto off = pack::format::load<std::uint64_t>(b, at + pack::format::dir::kOffsetAt);
    const auto size = pack::format::load<std::uint64_t>(b, at + pack::format::dir::kSizeAt);
    pack::format::store<std::uint64_t>(b, at + pack::format::dir::kChecksumAt,
                                       XXH3_64bits(b.data() + off, size));
  }
  std::vector<std::byte> h(b.begin(), b.begin() + pack::format::kHeaderSize);
  std::fill_n(h.begin() + pack::format::header::kHeaderChecksumAt, 8, std::byte{0});
  pack::format::store<std::uint64_t>(b, pack::format::header::kHeaderChecksumAt,
                                     XXH3_64bits(h.data(), h.size()));
}

// Absolute byte of fragment record k.
inline std::size_t record_at(const std::vector<std::byte>& b, std::uint32_t k) {
  const std::size_t dir =
      pack::format::kHeaderFixedSize + 3 * pack::format::kDirectoryEntrySize;  // sequences
  const auto off = pack::format::load<std::uint64_t>(b, dir + pack::format::dir::kOffsetAt);
  const auto seqs = pack::format::load<std::uint32_t>(b, off);
  const auto labels = pack::format::load<std::uint32_t>(b, off + 12);
  return off + pack::format::kSequencesHeaderSize + std::size_t{seqs} * pack::format::kSequenceRecordSize +
         std::size_t{labels} * pack::format::kStringRefSize +
         std::size_t{k} * pack::format::kFragmentRecordSize;
}

}  // namespace signcom::test
