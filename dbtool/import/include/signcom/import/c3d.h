#pragma once
// C3D reader: header, parameter section and 3D point data (analog samples are skipped).
// INT (scaled 16-bit) and REAL (float) storage; processor types Intel (little-endian IEEE),
// DEC (little-endian words, VAX F floating point) and SGI/MIPS (big-endian IEEE).
// A sample whose residual word is negative is invalid (MarkerSet::valid = 0).
// Writer bugs that the Python reader `c3d` reads past are read past here too: a data start block of 0
// in the header or in POINT:DATA_START (the other one is used), and a last parameter record whose
// offset to the next leaves the parameter section (its length comes from the parameter header).
// Error messages quote file bytes (names) escaped: non-printable bytes as \xNN.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/core/motion.h"

namespace signcom::import {

enum class C3dProcessor : std::uint8_t { intel, dec, mips };
std::string_view to_string(C3dProcessor p);  // "intel" | "dec" | "mips"

struct C3dFile {
  C3dProcessor processor = C3dProcessor::intel;
  bool real_storage = false;  // true: float samples (POINT:SCALE < 0); false: scaled int16
  float scale = 1.0f;         // POINT:SCALE (absolute value)
  std::uint32_t first_frame = 1, last_frame = 0;
  std::uint32_t analog_per_frame = 0;  // analog samples per 3D frame, all channels (skipped)
  MarkerSet markers;                   // labels from POINT:LABELS then LABELS2..., cut to POINT:USED
  // Per frame and marker: the low byte of the residual word times |scale| (INT and REAL storage alike,
  // as the Python `c3d` reader gives it); -1 where the sample is invalid.
  std::vector<float> residuals;
  std::string units;  // POINT:UNITS when present ("mm")
};

Result<C3dFile> read_c3d(std::span<const std::byte> bytes, std::string_view source);
Result<C3dFile> read_c3d_file(const std::filesystem::path& path);

}  // namespace signcom::import
