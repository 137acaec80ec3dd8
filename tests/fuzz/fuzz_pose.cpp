// libFuzzer target: pose-format (.pose) bytes through signcom::import::read_pose. Nothing may crash;
// a file that reads must be self-consistent, and its last point must be readable through the
// accessors (ASan catches an access past the arrays). Seeds: tests/fuzz/seeds/pose (small files cut
// from the real signers' files by tests/fuzz/seeds/make_pose_seeds.py).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "signcom/import/pose.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  auto pose = signcom::import::read_pose(bytes, "fuzz.pose");
  if (!pose) return 0;
  const std::size_t samples = std::size_t{pose->frame_count} * pose->people_count * pose->point_count;
  if (pose->confidence.size() != samples || pose->data.size() != samples * pose->dims) std::abort();
  if (samples > 0) {
    volatile float sink = pose->point(pose->frame_count - 1, pose->people_count - 1, pose->point_count - 1).x;
    sink = pose->point_confidence(pose->frame_count - 1, pose->people_count - 1, pose->point_count - 1);
    (void)sink;
  }
  (void)pose->find(pose->components.back().name);
  return 0;
}
