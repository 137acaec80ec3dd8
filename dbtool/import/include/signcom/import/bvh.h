#pragma once
// BVH (Biovision hierarchy) reader and writer.
// Reads HIERARCHY (ROOT / JOINT / End Site, OFFSET, CHANNELS in any order and any subset, on any
// joint) and MOTION (Frames, Frame Time, one line of values per frame). Euler angles are turned into
// quaternions in the order the channels are listed: "Zrotation Xrotation Yrotation" gives
// q = Rz * Rx * Ry (intrinsic, as BVH tools apply them). Accepts CRLF, tabs and runs of blanks.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/core/motion.h"

namespace signcom::import {

enum class BvhChannel : std::uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

struct BvhFile {
  Motion motion;                                  // parts left at LowerBody: the manifest assigns them
  std::vector<std::vector<BvhChannel>> channels;  // per joint, in file order
  std::uint32_t frames_announced = 0;             // "Frames:" value
  bool truncated = false;                         // fewer frame lines than announced (accepted, reported)
};

struct BvhReadOptions {
  // When false, a file with fewer frame lines than "Frames:" announces is an error; when true it is
  // read up to its last complete line and BvhFile::truncated is set.
  bool allow_truncated = true;
};

// `source` names the input in errors ("take01.bvh:12:5: expected '{' after joint name, found 'OFFSET'").
Result<BvhFile> read_bvh(std::string_view text, std::string_view source, BvhReadOptions options = {});
Result<BvhFile> read_bvh_file(const std::filesystem::path& path, BvhReadOptions options = {});

// Writes `motion` as BVH: every joint with "Zrotation Xrotation Yrotation" channels, joints with
// animated translation also with "Xposition Yposition Zposition" first; end sites as End Site.
// Values are printed with enough digits to read back within 1e-4 degrees.
void write_bvh(const Motion& motion, std::ostream& out);

}  // namespace signcom::import
