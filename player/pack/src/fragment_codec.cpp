// Decoder of one fragment payload (layout in fragment_codec.h). Every field is checked before use;
// Draco sees a section only after its size, its Draco header and its point count were checked here.

#include "signcom/pack/fragment_codec.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <string>

#include <draco/compression/decode.h>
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

// The residual streams of one section, read out of Draco.
struct Section {
  std::uint8_t order = 0;
  std::vector<std::int32_t> residuals;  // points x components
};

// The Draco header we write: "DRACO", bitstream 2.3, point cloud, sequential, no flags.
constexpr std::uint8_t kDracoHeader[11] = {'D', 'R', 'A', 'C', 'O', 2, 3, 0, 0, 0, 0};

Result<Section> read_section(Reader& r, int components, std::size_t expected_points, int index) {
  if (!r.has(5)) return truncated(r, 5, "section header");
  const std::size_t start = r.offset();
  Section section;
  section.order = r.u8();
  const std::uint32_t size = r.u32();
  const std::string where = at(start) + " (section " + std::to_string(index) + ")";
  if (expected_points == 0) {
    if (section.order != 0 || size != 0) {
      return fail(ErrorCode::mismatch, where,
                  "section holds " + std::to_string(size) + " bytes where its channels are all constant");
    }
    return section;
  }
  if (section.order != 1 && section.order != 2) {
    return fail(ErrorCode::bad_value, where,
                "prediction order " + std::to_string(section.order) + ", expected 1 or 2");
  }
  if (!r.has(size)) return truncated(r, size, "Draco section");
  const auto bytes = r.take(size);
  // Check what Draco would otherwise trust: its header and the point count that follows it.
  if (size < sizeof kDracoHeader + 4 ||
      std::memcmp(bytes.data(), kDracoHeader, sizeof kDracoHeader) != 0) {
    return fail(ErrorCode::decode, where, "section is not a sequential Draco point cloud of bitstream 2.3");
  }
  std::uint32_t points = 0;
  for (int i = 3; i >= 0; --i) {
    points = (points << 8) | std::to_integer<std::uint32_t>(bytes[sizeof kDracoHeader + static_cast<std::size_t>(i)]);
  }
  if (points != expected_points) {
    return fail(ErrorCode::decode, where,
                "Draco section has " + std::to_string(points) + " points, header implies " +
                    std::to_string(expected_points));
  }
  try {
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    draco::Decoder decoder;
    auto decoded = decoder.DecodePointCloudFromBuffer(&buffer);
    if (!decoded.ok()) {
      return fail(ErrorCode::decode, where, "Draco refused the section: " + decoded.status().error_msg_string());
    }
    const std::unique_ptr<draco::PointCloud> cloud = std::move(decoded).value();
    if (cloud->num_points() != expected_points || cloud->num_attributes() != 1) {
      return fail(ErrorCode::decode, where, "Draco section has an unexpected point or attribute count");
    }
    const draco::PointAttribute* att = cloud->attribute(0);
    if (att->attribute_type() != draco::GeometryAttribute::GENERIC || att->data_type() != draco::DT_INT32 ||
        att->num_components() != components) {
      return fail(ErrorCode::decode, where,
                  "Draco attribute is not GENERIC int32 with " + std::to_string(components) + " components");
    }
    section.residuals.resize(expected_points * static_cast<std::size_t>(components));
    for (std::size_t p = 0; p < expected_points; ++p) {
      const draco::AttributeValueIndex v = att->mapped_index(draco::PointIndex(static_cast<std::uint32_t>(p)));
      if (v.value() >= att->size() ||
          !att->ConvertValue<std::int32_t>(v, static_cast<std::int8_t>(components),
                                           section.residuals.data() + p * static_cast<std::size_t>(components))) {
        return fail(ErrorCode::decode, where, "Draco attribute value out of range");
      }
    }
  } catch (const std::exception& e) {
    return fail(ErrorCode::decode, where, std::string("Draco failed: ") + e.what());
  }
  return section;
}

// Rebuilds one channel component from its first value and its residuals (stride `stride` in
// `residuals`), writing frame_count values to `out` (stride 1). Values must stay in [lo, hi].
bool integrate(std::int32_t first, const std::int32_t* residuals, std::size_t stride, std::uint32_t frames,
               int order, std::int64_t lo, std::int64_t hi, std::int32_t* out) {
  std::int64_t prev2 = first;
  std::int64_t prev = first;
  out[0] = first;
  for (std::uint32_t t = 1; t < frames; ++t) {
    const std::int64_t r = residuals[(t - 1) * stride];
    const std::int64_t predicted = (order == 2 && t >= 2) ? 2 * prev - prev2 : prev;
    const std::int64_t v = predicted + r;
    if (v < lo || v > hi) return false;
    out[t] = static_cast<std::int32_t>(v);
    prev2 = prev;
    prev = v;
  }
  return true;
}

Result<void> decode_positions(Reader& r, std::uint32_t frames, std::uint16_t channels, int bits, int section_index,
                              std::span<glm::vec3> out, const char* what) {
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
  std::vector<std::uint8_t> modes(channels);
  std::size_t moving = 0;
  for (auto& m : modes) {
    m = r.u8();
    if (m != 0 && m != kModeConstant) {
      return fail(ErrorCode::bad_value, at(r.offset() - 1), std::string(what) + " channel mode " + std::to_string(m));
    }
    if (m == 0) ++moving;
  }
  std::vector<std::int32_t> first(std::size_t{channels} * 3);
  const std::int64_t hi = (std::int64_t{1} << bits) - 1;
  for (auto& v : first) {
    v = r.u16();
    if (v > hi) return fail(ErrorCode::bad_value, at(r.offset() - 2), std::string(what) + " value exceeds its bits");
  }
  const std::size_t points = frames > 1 ? moving * (frames - 1) : 0;
  auto section = read_section(r, 3, points, section_index);
  if (!section) return std::unexpected(section.error());
  std::vector<std::int32_t> track(frames);
  std::size_t slot = 0;
  for (std::size_t c = 0; c < channels; ++c) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t f0 = first[c * 3 + static_cast<std::size_t>(k)];
      if (modes[c] == kModeConstant) {
        std::fill(track.begin(), track.end(), f0);
      } else if (!integrate(f0, section->residuals.data() + slot * (frames - 1) * 3 + static_cast<std::size_t>(k), 3,
                            frames, section->order, 0, hi, track.data())) {
        return fail(ErrorCode::decode, at(start), std::string(what) + " residuals leave the quantisation range");
      }
      for (std::uint32_t t = 0; t < frames; ++t) {
        out[std::size_t{t} * channels + c][k] = pt.origin[k] + static_cast<float>(track[t]) * pt.step;
      }
    }
    if (modes[c] == 0) ++slot;
  }
  return {};
}

Result<void> decode_rotations(Reader& r, std::uint32_t frames, std::uint16_t joints, int bits,
                              std::span<glm::quat> out) {
  if (!r.has(joints)) return truncated(r, joints, "rotation modes");
  std::vector<std::uint8_t> modes(joints);
  std::size_t first_count = 0;
  std::size_t moving[2] = {0, 0};  // [dropped component, all components]
  for (auto& m : modes) {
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
  std::vector<std::int32_t> scales(joints);
  for (auto& v : scales) {
    v = r.u16();
    if (v < 1 || v > max_scale) {
      return fail(ErrorCode::bad_value, at(r.offset() - 2),
                  "rotation scale " + std::to_string(v) + ", expected 1 .. " + std::to_string(max_scale));
    }
  }
  std::vector<std::int32_t> first(first_count);
  {
    std::size_t i = 0;
    for (std::size_t j = 0; j < joints; ++j) {
      for (int k = 0; k < component_count(modes[j]); ++k, ++i) {
        first[i] = static_cast<std::int16_t>(r.u16());
        if (first[i] > scales[j] || first[i] < -scales[j]) {
          return fail(ErrorCode::bad_value, at(r.offset() - 2), "rotation value exceeds its scale");
        }
      }
    }
  }
  const std::size_t start = r.offset();
  Section sections[2];
  for (int s = 0; s < 2; ++s) {
    const std::size_t points = frames > 1 ? moving[s] * (frames - 1) : 0;
    auto section = read_section(r, s == 0 ? 3 : 4, points, s);
    if (!section) return std::unexpected(section.error());
    sections[s] = std::move(*section);
  }
  std::vector<std::int32_t> track(frames);
  std::size_t slot[2] = {0, 0};
  std::size_t first_at = 0;
  for (std::size_t j = 0; j < joints; ++j) {
    const std::int64_t scale = scales[j];
    const float inv = 1.0f / static_cast<float>(scale);
    const std::uint8_t mode = modes[j];
    const int n = component_count(mode);
    const int s = n == 4 ? 1 : 0;
    const int dropped = mode & kModeComponentMask;
    for (int k = 0; k < n; ++k) {
      const std::int32_t f0 = first[first_at + static_cast<std::size_t>(k)];
      if ((mode & kModeConstant) != 0) {
        std::fill(track.begin(), track.end(), f0);
      } else if (!integrate(f0,
                            sections[s].residuals.data() + slot[s] * (frames - 1) * static_cast<std::size_t>(n) +
                                static_cast<std::size_t>(k),
                            static_cast<std::size_t>(n), frames, sections[s].order, -scale, scale, track.data())) {
        return fail(ErrorCode::decode, at(start), "rotation residuals leave the quantisation range");
      }
      // Stored component k is quaternion component k, skipping the dropped one.
      const int component = (n == 3 && k >= dropped) ? k + 1 : k;
      for (std::uint32_t t = 0; t < frames; ++t) {
        glm::quat& q = out[std::size_t{t} * joints + j];
        const float c = static_cast<float>(track[t]) * inv;
        switch (component) {
          case 0: q.x = c; break;
          case 1: q.y = c; break;
          case 2: q.z = c; break;
          default: q.w = c; break;
        }
      }
    }
    first_at += static_cast<std::size_t>(n);
    if ((mode & kModeConstant) == 0) ++slot[s];
    for (std::uint32_t t = 0; t < frames; ++t) {
      glm::quat& q = out[std::size_t{t} * joints + j];
      if (n == 3) {
        float sum = 0.0f;
        for (int k = 0; k < 4; ++k) {
          if (k != dropped) sum += q[k] * q[k];
        }
        const float rebuilt = std::sqrt(std::max(0.0f, 1.0f - sum));
        switch (dropped) {
          case 0: q.x = rebuilt; break;
          case 1: q.y = rebuilt; break;
          case 2: q.z = rebuilt; break;
          default: q.w = rebuilt; break;
        }
      }
      const float len = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
      q = len > 0.0f ? glm::quat(q.w / len, q.x / len, q.y / len, q.z / len) : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    }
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
  if (version != codec::kVersion) {
    return fail(ErrorCode::bad_version, at(4),
                "codec version " + std::to_string(version) + ", expected " + std::to_string(codec::kVersion));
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
      if (auto sec = read_section(r, 3, 0, s); !sec) return std::unexpected(sec.error());
    }
  }
  if (translated > 0) {
    if (auto ok = decode_positions(r, frames, translated, position_bits, 2, out.translations, "translation table"); !ok)
      return ok;
  } else if (auto sec = read_section(r, 3, 0, 2); !sec) {
    return std::unexpected(sec.error());
  }
  if (markers > 0) {
    const std::size_t mask_bytes = (f * markers + 7) / 8;
    // The validity mask precedes the marker table so that the table's section comes last.
    if (!r.has(mask_bytes)) return truncated(r, mask_bytes, "marker validity mask");
    const auto mask = r.take(mask_bytes);
    for (std::size_t i = 0; i < f * markers; ++i) {
      out.marker_valid[i] = static_cast<std::uint8_t>((std::to_integer<unsigned>(mask[i / 8]) >> (i % 8)) & 1u);
    }
    if (auto ok = decode_positions(r, frames, markers, position_bits, 3, out.markers, "marker table"); !ok) return ok;
  } else if (auto sec = read_section(r, 3, 0, 3); !sec) {
    return std::unexpected(sec.error());
  }
  if (r.remaining() != 0) {
    return fail(ErrorCode::bad_value, at(r.offset()),
                std::to_string(r.remaining()) + " bytes follow the last section");
  }
  return {};
}

}  // namespace signcom::pack
