// libFuzzer target: a whole .scpk pack from bytes. PackReader::from_bytes either refuses the bytes with
// an Error or gives a reader; verify() then checks every fragment, and every fragment is decoded once
// more through decode_fragment() into buffers sized by fragment_shape(), and a frame range of it
// through decode_payload_frames() into buffers sized for the range. Nothing may crash; a fragment
// whose record the reader marked damaged at open must refuse every read and decode, and when the
// whole fragment decodes, the range must decode to the same values (it aborts otherwise, which
// libFuzzer reports as a crash).
// Seeds: tests/data/pack/*.scpk.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "signcom/pack/pack_reader.h"

namespace {
// Bounds the buffers one input may make the target allocate (libFuzzer's RSS limit is 2 GiB).
constexpr std::size_t kMaxElements = std::size_t{1} << 22;
constexpr std::uint32_t kMaxDecodedFragments = 256;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace signcom::pack;
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  auto reader = PackReader::from_bytes(bytes);
  if (!reader) return 0;
  (void)reader->verify();
  (void)reader->find_sequence("take01");
  (void)reader->max_fragment_shape();
  for (const FragmentDamage& d : reader->damaged_fragments())
    if (d.index >= reader->fragments().size() || !reader->fragments()[d.index].damaged) std::abort();
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations, markers;
  std::vector<std::uint8_t> valid;
  FragmentBuffers part;
  const auto fragments = reader->fragments();
  const auto count =
      static_cast<std::uint32_t>(std::min<std::size_t>(fragments.size(), kMaxDecodedFragments));
  for (std::uint32_t i = 0; i < count; ++i) {
    FragmentView view = reader->fragment_shape(i);
    const std::size_t frames = view.frame_count;
    const std::size_t r = frames * view.joint_count, t = frames * view.translated_count,
                      m = frames * view.marker_count;
    if (r > kMaxElements || t > kMaxElements || m > kMaxElements) continue;
    rotations.resize(r);
    translations.resize(t);
    markers.resize(m);
    valid.resize(m);
    view.rotations = rotations;
    view.translations = translations;
    view.markers = markers;
    view.marker_valid = valid;
    const auto decoded = reader->decode_fragment(i, view);
    if (const auto payload = reader->fragment_payload(i); payload && frames > 0) {
      // A range chosen by the input's size: any first frame, any count that stays inside.
      const auto first = static_cast<std::uint32_t>((size + i) % frames);
      const auto range_count = static_cast<std::uint32_t>(1 + (size / 7 + i) % (frames - first));
      FragmentView shape = view;
      shape.frame_count = range_count;
      FragmentView v = part.fit(shape);
      v.frame_count = view.frame_count;
      const auto ranged = reader->decode_payload_frames(i, *payload, v, {first, range_count});
      if (decoded) {
        auto same = [&](const auto& whole, const auto& got, std::size_t width) {
          return width == 0 || std::memcmp(whole.data() + first * width, got.data(),
                                           range_count * width * sizeof(got[0])) == 0;
        };
        if (!ranged || !same(view.rotations, v.rotations, view.joint_count) ||
            !same(view.translations, v.translations, view.translated_count) ||
            !same(view.markers, v.markers, view.marker_count) ||
            !same(view.marker_valid, v.marker_valid, view.marker_count))
          std::abort();
      }
    }
    if (fragments[i].damaged != (reader->fragment_damage(i) != nullptr)) std::abort();
    if (fragments[i].damaged && (decoded || reader->fragment_payload(i) || reader->check_payload(i, {})))
      std::abort();
    (void)reader->fragment_where(i);
    const FragmentInfo& f = fragments[i];
    (void)reader->fragment_index(f.sequence, f.part, f.first_frame);
  }
  return 0;
}
