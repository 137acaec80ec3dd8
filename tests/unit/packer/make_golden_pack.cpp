// Writes a golden pack (tests/data/pack/golden-v1.scpk, golden-v2.scpk) from the definitions in
// tests/unit/pack/golden_pack.h and pack_test_data.h. Usage: make_golden_pack <out.scpk> [VERSION]
// (VERSION 1 or 2, default 2).

#include <cstdio>
#include <string>

#include "golden_pack.h"
#include "pack_test_data.h"
#include "signcom/packer/pack_writer.h"

int main(int argc, char** argv) {
  namespace g = signcom::test::golden;
  const std::string version = argc == 3 ? argv[2] : "2";
  if ((argc != 2 && argc != 3) || (version != "1" && version != "2")) {
    std::fprintf(stderr, "usage: make_golden_pack <out.scpk> [1|2]\n");
    return 2;
  }
  const signcom::Skeleton skeleton = signcom::test::small_skeleton();
  const signcom::Motion m0 = signcom::test::synthetic_motion(skeleton, g::kSeq0Frames, g::kSeq0FrameTime);
  const signcom::MarkerSet f0 =
      signcom::test::synthetic_markers(g::kSeq0Markers, g::kSeq0Frames, 1.0 / g::kSeq0FrameTime);
  const signcom::Motion m1 = signcom::test::synthetic_motion(skeleton, g::kSeq1Frames, g::kSeq1FrameTime);
  signcom::packer::PackInput in;
  in.skeleton = skeleton;
  in.sequences = {{std::string(g::kSeq0Name), &m0, &f0}, {std::string(g::kSeq1Name), &m1, nullptr}};
  in.index_section = g::index_blob();
  in.face_section = g::face_blob();
  in.codec.rotation_bits = g::kRotationBits;
  in.codec.position_bits = g::kPositionBits;
  in.codec.marker_step = g::kMarkerStep;
  in.format_version = version == "1" ? 1u : 2u;
  in.fragment_frames = g::kFragmentFrames;
  in.unit = std::string(g::kUnit);
  auto st = signcom::packer::write_pack(in, argv[1]);
  if (!st) {
    std::fprintf(stderr, "%s\n", st.error().to_string().c_str());
    return 1;
  }
  std::printf("%s: %llu bytes, %llu fragments\n", argv[1], static_cast<unsigned long long>(st->file_bytes),
              static_cast<unsigned long long>(st->fragments));
  return 0;
}
