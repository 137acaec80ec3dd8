// Decoder of one fragment payload (layout in fragment_codec.h). Every field is checked before use;
// Draco sees a section only after its size, its Draco header and its point count were checked here.

#include "signcom/pack/fragment_codec.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <draco/compression/decode.h>
#include <draco/compression/entropy/symbol_decoding.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/macros.h>
#include <draco/point_cloud/point_cloud.h>

namespace signcom::pack {
namespace {

using codec::kModeAllComponents;
using codec::kModeComponentMask;
using codec::kModeConstant;

std::string at(std::size_t offset) { return "fragment payload@byte " + std::to_string(offset); }

// A bounds-checked little-endian reader over the payload.
class Reader {
 public:
  explicit Reader(std::span<const std::byte> bytes) : bytes_(bytes) {}

  std::size_t offset() const { return offset_; }
  std::size_t remaining() const { return bytes_.size() - offset_; }
  bool has(std::size_t n) const { return n <= remaining(); }

  // Callers check has() first.
  std::uint8_t u8() { return std::to_integer<std::uint8_t>(bytes_[offset_++]); }
  std::uint16_t u16() {
    const auto lo = u8();
    const auto hi = u8();
    return static_cast<std::uint16_t>(lo | (hi << 8));
  }
  std::uint32_t u32() {
    const std::uint32_t lo = u16();
    const std::uint32_t hi = u16();
    return lo | (hi << 16);
  }
  float f32() {
    const std::uint32_t v = u32();
    float f;
    std::memcpy(&f, &v, sizeof f);
    return f;
  }
  std::span<const std::byte> take(std::size_t n) {
    auto s = bytes_.subspan(offset_, n);
    offset_ += n;
    return s;
  }

 private:
  std::span<const std::byte> bytes_;
  std::size_t offset_ = 0;
};

std::unexpected<Error> truncated(const Reader& r, std::size_t need, const char* what) {
  return fail(ErrorCode::truncated, at(r.offset()),
              std::string("payload ends inside the ") + what + ": " + std::to_string(need) +
                  " bytes needed, " + std::to_string(r.remaining()) + " left");
}

int component_count(std::uint8_t mode) {
  return (mode & kModeComponentMask) == kModeAllComponents ? 4 : 3;
}

// Quantised samples of one position table (translations or markers).
struct PositionTable {
  float origin[3] = {0.0f, 0.0f, 0.0f};
  float step = 0.0f;
};

// Per-thread scratch reused by every decode on the thread: after the first decodes of the largest
// fragment shape, decoding allocates nothing of its own (Draco still allocates inside its decoder).
struct Scratch {
  std::vector<std::uint8_t> modes;
  std::vector<std::int32_t> scales;
  std::vector<std::int32_t> first;
  std::vector<std::int32_t> residuals[2];  // rotation sections (3 and 4 components)
  std::vector<std::int32_t> position_residuals;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// One section's residuals, read out of Draco into `residuals` (points x components).
struct Section {
  std::uint8_t order = 0;
  const std::int32_t* residuals = nullptr;
};

// The Draco header we write: "DRACO", bitstream 2.3, point cloud, sequential, no flags.
constexpr std::uint8_t kDracoHeader[11] = {'D', 'R', 'A', 'C', 'O', 2, 3, 0, 0, 0, 0};

// The bytes our encoder writes between the point count and the entropy-coded symbols of a
// section: one attributes decoder holding one attribute (GENERIC, DT_INT32, `components`
// components, not normalised, unique id 0), decoded by the sequential integer decoder, with no
// prediction (-2), compressed. Index kComponentsAt is the component count.
constexpr std::uint8_t kAttributeLayout[10] = {1, 1, 4, 5, 0, 0, 0, 1, 0xfe, 1};
constexpr std::size_t kComponentsAt = 4;
constexpr std::size_t kSymbolsAt = sizeof kDracoHeader + 4 + sizeof kAttributeLayout;

// Fast path for the exact layout above: decodes the symbols with Draco's entropy decoder straight
// into `dst` (points x components) and maps them to signed values as Draco's integer decoder does,
// without building a point cloud. Returns false when the bytes have another layout or the symbols
// do not decode to exactly the section; the caller then lets Draco's full decoder judge them.
bool decode_section_fast(std::span<const std::byte> bytes, int components, std::size_t points, std::int32_t* dst) {
  if (bytes.size() <= kSymbolsAt) return false;
  for (std::size_t i = 0; i < sizeof kAttributeLayout; ++i) {
    const std::uint8_t want = i == kComponentsAt ? static_cast<std::uint8_t>(components) : kAttributeLayout[i];
    if (std::to_integer<std::uint8_t>(bytes[sizeof kDracoHeader + 4 + i]) != want) return false;
  }
  const std::size_t values = points * static_cast<std::size_t>(components);
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()) + kSymbolsAt, bytes.size() - kSymbolsAt);
  buffer.set_bitstream_version(DRACO_BITSTREAM_VERSION(2, 3));
  // Signed and unsigned variants of one integer type may alias.
  auto* symbols = reinterpret_cast<std::uint32_t*>(dst);
  if (!draco::DecodeSymbols(static_cast<std::uint32_t>(values), components, &buffer, symbols)) return false;
  if (buffer.remaining_size() != 0) return false;
  for (std::size_t i = 0; i < values; ++i) {
    // Draco's symbol mapping: even symbols are s / 2, odd ones -(s / 2) - 1.
    const std::uint32_t sym = symbols[i];
    const std::uint32_t mag = sym >> 1;
    dst[i] = (sym & 1u) != 0 ? -static_cast<std::int32_t>(mag) - 1 : static_cast<std::int32_t>(mag);
  }
  return true;
}

// Reads one section; its residuals land in `storage` (resized, capacity kept between calls).
Result<Section> read_section(Reader& r, int components, std::size_t expected_points, int index,
                             std::vector<std::int32_t>* storage) {
  if (!r.has(5)) return truncated(r, 5, "section header");
  const std::size_t start = r.offset();
  Section section;
  section.order = r.u8();
  const std::uint32_t size = r.u32();
  if (expected_points == 0) {
    if (section.order != 0 || size != 0) {
      return fail(ErrorCode::mismatch, at(start) + " (section " + std::to_string(index) + ")",
                  "section holds " + std::to_string(size) + " bytes where its channels are all constant");
    }
    return section;
  }
  auto where = [&] { return at(start) + " (section " + std::to_string(index) + ")"; };
  if (section.order != 1 && section.order != 2) {
    return fail(ErrorCode::bad_value, where(),
                "prediction order " + std::to_string(section.order) + ", expected 1 or 2");
  }
  if (!r.has(size)) return truncated(r, size, "Draco section");
  const auto bytes = r.take(size);
  // Check what Draco would otherwise trust: its header and the point count that follows it.
  if (size < sizeof kDracoHeader + 4 ||
      std::memcmp(bytes.data(), kDracoHeader, sizeof kDracoHeader) != 0) {
    return fail(ErrorCode::decode, where(), "section is not a sequential Draco point cloud of bitstream 2.3");
  }
  std::uint32_t points = 0;
  for (int i = 3; i >= 0; --i) {
    points = (points << 8) | std::to_integer<std::uint32_t>(bytes[sizeof kDracoHeader + static_cast<std::size_t>(i)]);
  }
  if (points != expected_points) {
    return fail(ErrorCode::decode, where(),
                "Draco section has " + std::to_string(points) + " points, header implies " +
                    std::to_string(expected_points));
  }
  const std::size_t n = static_cast<std::size_t>(components);
  try {
    storage->resize(expected_points * n);
    if (decode_section_fast(bytes, components, expected_points, storage->data())) {
      section.residuals = storage->data();
      return section;
    }
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    draco::Decoder decoder;
    auto decoded = decoder.DecodePointCloudFromBuffer(&buffer);
    if (!decoded.ok()) {
      return fail(ErrorCode::decode, where(), "Draco refused the section: " + decoded.status().error_msg_string());
    }
    const std::unique_ptr<draco::PointCloud> cloud = std::move(decoded).value();
    if (cloud->num_points() != expected_points || cloud->num_attributes() != 1) {
      return fail(ErrorCode::decode, where(), "Draco section has an unexpected point or attribute count");
    }
    const draco::PointAttribute* att = cloud->attribute(0);
    if (att->attribute_type() != draco::GeometryAttribute::GENERIC || att->data_type() != draco::DT_INT32 ||
        att->num_components() != components) {
      return fail(ErrorCode::decode, where(),
                  "Draco attribute is not GENERIC int32 with " + std::to_string(components) + " components");
    }
    std::int32_t* dst = storage->data();
    const draco::DataBuffer* data = att->buffer();
    const std::size_t row = n * sizeof(std::int32_t);
    const std::int64_t stride = att->byte_stride();
    const std::int64_t offset = att->byte_offset();
    if (data == nullptr || stride < static_cast<std::int64_t>(row) || offset < 0) {
      return fail(ErrorCode::decode, where(), "Draco attribute buffer has an unexpected layout");
    }
    const std::size_t ustride = static_cast<std::size_t>(stride);
    const std::size_t uoffset = static_cast<std::size_t>(offset);
    // Every value index used below is < att->size(); its row must lie inside the buffer.
    if (att->size() == 0 || uoffset + (att->size() - 1) * ustride + row > data->data_size()) {
      return fail(ErrorCode::decode, where(), "Draco attribute buffer is smaller than its values");
    }
    const std::uint8_t* base = data->data() + uoffset;
    if (att->is_mapping_identity()) {
      if (att->size() < expected_points) {
        return fail(ErrorCode::decode, where(), "Draco attribute has fewer values than points");
      }
      if (ustride == row) {
        std::memcpy(dst, base, expected_points * row);
      } else {
        for (std::size_t p = 0; p < expected_points; ++p) std::memcpy(dst + p * n, base + p * ustride, row);
      }
    } else {
      for (std::size_t p = 0; p < expected_points; ++p) {
        const draco::AttributeValueIndex v = att->mapped_index(draco::PointIndex(static_cast<std::uint32_t>(p)));
        if (v.value() >= att->size()) return fail(ErrorCode::decode, where(), "Draco attribute value out of range");
        std::memcpy(dst + p * n, base + std::size_t{v.value()} * ustride, row);
      }
    }
  } catch (const std::exception& e) {
    return fail(ErrorCode::decode, where(), std::string("Draco failed: ") + e.what());
  }
  section.residuals = storage->data();
  return section;
}

// Rebuilds the N interleaved components of one channel from their first values and residuals
// (frames - 1 rows of N, row t - 1 for frame t), calling emit(t, values) for every frame 0 ..
// frames - 1. Returns false as soon as a value leaves [lo, hi].
template <int N, int Order, class Emit>
bool integrate(const std::int32_t* first, const std::int32_t* residuals, std::uint32_t frames, std::int32_t lo,
               std::int32_t hi, Emit&& emit) {
  std::int64_t prev[N];
  std::int64_t delta[N];  // prev - prev2 (order 2)
  std::int32_t v[N];
  for (int k = 0; k < N; ++k) {
    prev[k] = first[k];
    delta[k] = 0;
    v[k] = first[k];
  }
  emit(std::uint32_t{0}, v);
  bool ok = true;
  for (std::uint32_t t = 1; t < frames; ++t) {
    const std::int32_t* r = residuals + std::size_t{t - 1} * N;
    for (int k = 0; k < N; ++k) {
      // Order 2 predicts 2 prev - prev2 = prev + delta from frame 2 on; frame 1 predicts prev.
      const std::int64_t next = prev[k] + (Order == 2 ? delta[k] : 0) + r[k];
      ok &= next >= lo && next <= hi;
      if (Order == 2) delta[k] = next - prev[k];
      prev[k] = next;
      v[k] = static_cast<std::int32_t>(next);
    }
    // Stopping keeps values bounded, so the int64 arithmetic never overflows.
    if (!ok) return false;
    emit(t, v);
  }
  return true;
}

template <int N, class Emit>
bool integrate_order(int order, const std::int32_t* first, const std::int32_t* residuals, std::uint32_t frames,
                     std::int32_t lo, std::int32_t hi, Emit&& emit) {
  return order == 2 ? integrate<N, 2>(first, residuals, frames, lo, hi, emit)
                    : integrate<N, 1>(first, residuals, frames, lo, hi, emit);
}

// Decodes one position table and its section. With `common_mode` (markers from codec version 3)
// the section's first channel is added to every channel's residuals.
Result<void> decode_positions(Reader& r, std::uint32_t frames, std::uint16_t channels, int bits, int section_index,
                              bool common_mode, std::span<glm::vec3> out, const char* what) {
  const std::size_t table = 16 + std::size_t{channels} * 7;
  if (!r.has(table)) return truncated(r, table, what);
  const std::size_t start = r.offset();
  PositionTable pt;
  for (float& o : pt.origin) o = r.f32();
  pt.step = r.f32();
  if (!std::isfinite(pt.origin[0]) || !std::isfinite(pt.origin[1]) || !std::isfinite(pt.origin[2]) ||
      !std::isfinite(pt.step) || pt.step < 0.0f) {
    return fail(ErrorCode::bad_value, at(start), std::string(what) + " origin or step is not finite");
  }
  Scratch& s = scratch();
  s.modes.resize(channels);
  std::size_t moving = 0;
  for (auto& m : s.modes) {
    m = r.u8();
    if (m != 0 && m != kModeConstant) {
      return fail(ErrorCode::bad_value, at(r.offset() - 1), std::string(what) + " channel mode " + std::to_string(m));
    }
    if (m == 0) ++moving;
  }
  s.first.resize(std::size_t{channels} * 3);
  const std::int32_t hi = static_cast<std::int32_t>((std::int64_t{1} << bits) - 1);
  for (auto& v : s.first) {
    v = r.u16();
    if (v > hi) return fail(ErrorCode::bad_value, at(r.offset() - 2), std::string(what) + " value exceeds its bits");
  }
  const std::size_t lead = common_mode && moving > 0 ? 1 : 0;
  const std::size_t points = frames > 1 ? (moving + lead) * (frames - 1) : 0;
  auto section = read_section(r, 3, points, section_index, &s.position_residuals);
  if (!section) return std::unexpected(section.error());
  if (lead != 0) {
    // The section's storage is this thread's scratch: the common channel is added in place.
    const std::size_t row = std::size_t{frames - 1} * 3;
    std::int32_t* res = s.position_residuals.data();
    for (std::size_t c = 1; c <= moving; ++c) {
      std::int32_t* dst = res + c * row;
      bool ok = true;
      for (std::size_t i = 0; i < row; ++i) {
        const std::int64_t v = std::int64_t{dst[i]} + res[i];
        ok &= v >= std::numeric_limits<std::int32_t>::min() && v <= std::numeric_limits<std::int32_t>::max();
        dst[i] = static_cast<std::int32_t>(v);
      }
      if (!ok) return fail(ErrorCode::decode, at(start), std::string(what) + " residuals overflow");
    }
  }
  const glm::vec3 origin(pt.origin[0], pt.origin[1], pt.origin[2]);
  const float step = pt.step;
  glm::vec3* dst = out.data();
  std::size_t slot = 0;
  for (std::size_t c = 0; c < channels; ++c) {
    const std::int32_t* f0 = s.first.data() + c * 3;
    if (s.modes[c] == kModeConstant) {
      const glm::vec3 p(origin.x + static_cast<float>(f0[0]) * step, origin.y + static_cast<float>(f0[1]) * step,
                        origin.z + static_cast<float>(f0[2]) * step);
      for (std::uint32_t t = 0; t < frames; ++t) dst[std::size_t{t} * channels + c] = p;
      continue;
    }
    const std::int32_t* res = section->residuals + (slot + lead) * (frames - 1) * 3;
    ++slot;
    auto emit = [&](std::uint32_t t, const std::int32_t* v) {
      dst[std::size_t{t} * channels + c] =
          glm::vec3(origin.x + static_cast<float>(v[0]) * step, origin.y + static_cast<float>(v[1]) * step,
                    origin.z + static_cast<float>(v[2]) * step);
    };
    if (!integrate_order<3>(section->order, f0, res, frames, 0, hi, emit)) {
      return fail(ErrorCode::decode, at(start), std::string(what) + " residuals leave the quantisation range");
    }
  }
  return {};
}

// Writes one decoded rotation: the N stored components (quantised, scale `inv`), the dropped one
// rebuilt when N == 3, normalised.
template <int N>
inline glm::quat make_quat(const std::int32_t* v, float inv, int dropped) {
  float c[4];
  if constexpr (N == 4) {
    for (int k = 0; k < 4; ++k) c[k] = static_cast<float>(v[k]) * inv;
  } else {
    float sum = 0.0f;
    for (int k = 0, i = 0; k < 4; ++k) {
      if (k == dropped) continue;
      c[k] = static_cast<float>(v[i++]) * inv;
      sum += c[k] * c[k];
    }
    c[dropped] = std::sqrt(std::max(0.0f, 1.0f - sum));
  }
  const float len2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3];
  if (!(len2 > 0.0f)) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  const float il = 1.0f / std::sqrt(len2);
  return glm::quat(c[3] * il, c[0] * il, c[1] * il, c[2] * il);
}

Result<void> decode_rotations(Reader& r, std::uint32_t frames, std::uint16_t joints, int bits,
                              std::span<glm::quat> out) {
  if (!r.has(joints)) return truncated(r, joints, "rotation modes");
  Scratch& s = scratch();
  s.modes.resize(joints);
  std::size_t first_count = 0;
  std::size_t moving[2] = {0, 0};  // [dropped component, all components]
  for (auto& m : s.modes) {
    m = r.u8();
    if ((m & ~(kModeComponentMask | kModeConstant)) != 0 || (m & kModeComponentMask) > kModeAllComponents) {
      return fail(ErrorCode::bad_value, at(r.offset() - 1), "rotation mode " + std::to_string(m));
    }
    const int n = component_count(m);
    first_count += static_cast<std::size_t>(n);
    if ((m & kModeConstant) == 0) ++moving[n == 4 ? 1 : 0];
  }
  if (!r.has(std::size_t{joints} * 2 + first_count * 2)) {
    return truncated(r, std::size_t{joints} * 2 + first_count * 2, "rotation scales and first frames");
  }
  const std::int32_t max_scale = codec::rotation_scale(bits);
  s.scales.resize(joints);
  for (auto& v : s.scales) {
    v = r.u16();
    if (v < 1 || v > max_scale) {
      return fail(ErrorCode::bad_value, at(r.offset() - 2),
                  "rotation scale " + std::to_string(v) + ", expected 1 .. " + std::to_string(max_scale));
    }
  }
  s.first.resize(first_count);
  {
    std::size_t i = 0;
    for (std::size_t j = 0; j < joints; ++j) {
      for (int k = 0; k < component_count(s.modes[j]); ++k, ++i) {
        s.first[i] = static_cast<std::int16_t>(r.u16());
        if (s.first[i] > s.scales[j] || s.first[i] < -s.scales[j]) {
          return fail(ErrorCode::bad_value, at(r.offset() - 2), "rotation value exceeds its scale");
        }
      }
    }
  }
  const std::size_t start = r.offset();
  Section sections[2];
  for (int k = 0; k < 2; ++k) {
    const std::size_t points = frames > 1 ? moving[k] * (frames - 1) : 0;
    auto section = read_section(r, k == 0 ? 3 : 4, points, k, &s.residuals[k]);
    if (!section) return std::unexpected(section.error());
    sections[k] = *section;
  }
  glm::quat* dst = out.data();
  std::size_t slot[2] = {0, 0};
  std::size_t first_at = 0;
  for (std::size_t j = 0; j < joints; ++j) {
    const std::int32_t scale = s.scales[j];
    const float inv = 1.0f / static_cast<float>(scale);
    const std::uint8_t mode = s.modes[j];
    const int n = component_count(mode);
    const int k = n == 4 ? 1 : 0;
    const int dropped = mode & kModeComponentMask;
    const std::int32_t* f0 = s.first.data() + first_at;
    first_at += static_cast<std::size_t>(n);
    if ((mode & kModeConstant) != 0) {
      const glm::quat q = n == 4 ? make_quat<4>(f0, inv, dropped) : make_quat<3>(f0, inv, dropped);
      for (std::uint32_t t = 0; t < frames; ++t) dst[std::size_t{t} * joints + j] = q;
      continue;
    }
    const std::int32_t* res = sections[k].residuals + slot[k] * (frames - 1) * static_cast<std::size_t>(n);
    ++slot[k];
    bool ok;
    if (n == 4) {
      ok = integrate_order<4>(sections[k].order, f0, res, frames, -scale, scale,
                              [&](std::uint32_t t, const std::int32_t* v) {
                                dst[std::size_t{t} * joints + j] = make_quat<4>(v, inv, dropped);
                              });
    } else {
      ok = integrate_order<3>(sections[k].order, f0, res, frames, -scale, scale,
                              [&](std::uint32_t t, const std::int32_t* v) {
                                dst[std::size_t{t} * joints + j] = make_quat<3>(v, inv, dropped);
                              });
    }
    if (!ok) return fail(ErrorCode::decode, at(start), "rotation residuals leave the quantisation range");
  }
  return {};
}

}  // namespace

Result<void> decode_fragment(std::span<const std::byte> payload, const FragmentView& out) {
  Reader r(payload);
  if (!r.has(codec::kFixedHeaderSize)) return truncated(r, codec::kFixedHeaderSize, "codec header");
  for (std::uint8_t m : codec::kMagic) {
    if (r.u8() != m) {
      return fail(ErrorCode::bad_magic, at(0), "fragment payload does not start with \"SCFC\"");
    }
  }
  const std::uint8_t version = r.u8();
  if (version < codec::kMinVersion || version > codec::kVersion) {
    return fail(ErrorCode::bad_version, at(4),
                "codec version " + std::to_string(version) + ", expected " + std::to_string(codec::kMinVersion) +
                    " to " + std::to_string(codec::kVersion));
  }
  const int rotation_bits = r.u8();
  const int position_bits = r.u8();
  r.u8();
  const std::uint32_t frames = r.u32();
  const std::uint16_t joints = r.u16();
  const std::uint16_t translated = r.u16();
  const std::uint16_t markers = r.u16();
  r.u16();
  if (frames != out.frame_count || joints != out.joint_count || translated != out.translated_count ||
      markers != out.marker_count) {
    return fail(ErrorCode::mismatch, at(8),
                "payload holds " + std::to_string(frames) + " frames, " + std::to_string(joints) + " joints, " +
                    std::to_string(translated) + " translations, " + std::to_string(markers) +
                    " markers; expected " + std::to_string(out.frame_count) + ", " +
                    std::to_string(out.joint_count) + ", " + std::to_string(out.translated_count) + ", " +
                    std::to_string(out.marker_count));
  }
  const std::size_t f = frames;
  if (out.rotations.size() < f * joints || out.translations.size() < f * translated ||
      out.markers.size() < f * markers || out.marker_valid.size() < f * markers) {
    return fail(ErrorCode::mismatch, at(8), "output spans are smaller than the fragment");
  }
  if (frames == 0) return fail(ErrorCode::bad_value, at(8), "fragment has no frames");
  if (joints > 0 && (rotation_bits < codec::kMinBits || rotation_bits > codec::kMaxBits)) {
    return fail(ErrorCode::bad_value, at(5), "rotation bits " + std::to_string(rotation_bits));
  }
  if ((translated > 0 || markers > 0) && (position_bits < codec::kMinBits || position_bits > codec::kMaxBits)) {
    return fail(ErrorCode::bad_value, at(6), "position bits " + std::to_string(position_bits));
  }
  if (joints > 0) {
    if (auto ok = decode_rotations(r, frames, joints, rotation_bits, out.rotations); !ok) return ok;
  } else {
    for (int s = 0; s < 2; ++s) {
      if (auto sec = read_section(r, 3, 0, s, nullptr); !sec) return std::unexpected(sec.error());
    }
  }
  if (translated > 0) {
    if (auto ok = decode_positions(r, frames, translated, position_bits, 2, false, out.translations,
                                   "translation table"); !ok)
      return ok;
  } else if (auto sec = read_section(r, 3, 0, 2, nullptr); !sec) {
    return std::unexpected(sec.error());
  }
  if (markers > 0) {
    const std::size_t mask_bytes = (f * markers + 7) / 8;
    // The validity mask precedes the marker table so that the table's section comes last.
    if (!r.has(mask_bytes)) return truncated(r, mask_bytes, "marker validity mask");
    const auto mask = r.take(mask_bytes);
    const std::size_t samples = f * markers;
    std::uint8_t* valid = out.marker_valid.data();
    for (std::size_t b = 0; b < samples / 8; ++b) {
      const unsigned bits = std::to_integer<unsigned>(mask[b]);
      for (unsigned i = 0; i < 8; ++i) valid[b * 8 + i] = static_cast<std::uint8_t>((bits >> i) & 1u);
    }
    for (std::size_t i = samples / 8 * 8; i < samples; ++i) {
      valid[i] = static_cast<std::uint8_t>((std::to_integer<unsigned>(mask[i / 8]) >> (i % 8)) & 1u);
    }
    if (auto ok = decode_positions(r, frames, markers, position_bits, 3, version >= 3, out.markers,
                                   "marker table"); !ok) return ok;
  } else if (auto sec = read_section(r, 3, 0, 3, nullptr); !sec) {
    return std::unexpected(sec.error());
  }
  if (r.remaining() != 0) {
    return fail(ErrorCode::bad_value, at(r.offset()),
                std::to_string(r.remaining()) + " bytes follow the last section");
  }
  return {};
}

}  // namespace signcom::pack
