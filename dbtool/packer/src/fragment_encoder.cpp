// Encoder of one fragment payload (layout in signcom/pack/fragment_codec.h).

#include "signcom/packer/fragment_encoder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <string>

#include <draco/compression/config/compression_shared.h>
#include <draco/compression/entropy/symbol_encoding.h>
#include <draco/core/encoder_buffer.h>
#include <draco/core/options.h>

#include "signcom/pack/fragment_codec.h"

namespace signcom::packer {
namespace {

namespace codec = signcom::pack::codec;

// A rotation component is dropped only when its magnitude stays at or above this over the whole
// fragment: rebuilding it then amplifies the others' quantisation error by at most sqrt(3).
constexpr float kDropComponentMinimum = 0.5f;

// Precision follows lever^kLeverExponent: below 1, joints near the tips get more than equal
// shares (errors along a chain do not all peak together). 0.6 keeps the model-space error of
// pirouette.bvh and the sample corpus's take01 under 0.30 mm at rotation_bits 15 (0.256 and
// 0.286 mm; 0.8 gave 0.303 and 0.348 mm, 0.7 0.286 and 0.318 mm) for 4% and 12% more bytes.
constexpr float kLeverExponent = 0.6f;

class Writer {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(std::byte{v}); }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v & 0xffu));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v & 0xffffu));
    u16(static_cast<std::uint16_t>(v >> 16));
  }
  void f32(float f) {
    std::uint32_t v;
    std::memcpy(&v, &f, sizeof v);
    u32(v);
  }
  void append(std::span<const std::byte> b) { bytes_.insert(bytes_.end(), b.begin(), b.end()); }
  std::vector<std::byte>& bytes() { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
};

// Quantised channels of one section, channel-major: channel c, frame t, component k at
// (c * frames + t) * components + k.
struct Channels {
  int components = 3;
  std::uint32_t frames = 0;
  std::vector<std::int32_t> values;
  std::size_t count() const {
    return frames == 0 ? 0 : values.size() / (std::size_t{frames} * static_cast<std::size_t>(components));
  }
};

// Residuals of `channels` (frames 1 .. frames-1 of each) for prediction `order`. With
// `common_mode`, a first channel holds per frame and component the median of the channels'
// residuals, and every channel's residuals are stored less it (channels that move together, the
// face markers carried by the head, then cost only their own motion).
std::vector<std::int32_t> residuals(const Channels& ch, int order, bool common_mode) {
  const std::size_t n = static_cast<std::size_t>(ch.components);
  const std::size_t rows = ch.frames - 1;
  std::vector<std::int32_t> out;
  const std::size_t lead = common_mode ? rows * n : 0;
  out.reserve(lead + ch.count() * rows * n);
  out.resize(lead);
  for (std::size_t c = 0; c < ch.count(); ++c) {
    const std::int32_t* v = ch.values.data() + c * ch.frames * n;
    for (std::size_t t = 1; t < ch.frames; ++t) {
      for (std::size_t k = 0; k < n; ++k) {
        const std::int32_t prev = v[(t - 1) * n + k];
        const std::int32_t predicted = (order == 2 && t >= 2) ? 2 * prev - v[(t - 2) * n + k] : prev;
        out.push_back(v[t * n + k] - predicted);
      }
    }
  }
  if (common_mode && ch.count() > 0) {
    // The median: a swapped or jumping marker does not move it.
    std::vector<std::int32_t> column(ch.count());
    for (std::size_t i = 0; i < rows * n; ++i) {
      for (std::size_t c = 0; c < ch.count(); ++c) column[c] = out[lead + c * rows * n + i];
      const auto mid = column.begin() + static_cast<std::ptrdiff_t>(column.size() / 2);
      std::nth_element(column.begin(), mid, column.end());
      out[i] = *mid;
    }
    for (std::size_t c = 0; c < ch.count(); ++c) {
      for (std::size_t i = 0; i < rows * n; ++i) out[lead + c * rows * n + i] -= out[i];
    }
  }
  return out;
}

// The bytes Draco's point-cloud encoder writes for one GENERIC int32 attribute of `components`
// components, sequential encoding, no prediction (the layout decode_fragment's fast path reads):
// Draco header (bitstream 2.3, point cloud, sequential), u32 point count, the attribute layout,
// then the values' symbols (Draco's signed-to-symbol mapping) entropy-coded by Draco's symbol
// encoder with `method`. Draco's own decoder reads these bytes as that point cloud.
Result<std::vector<std::byte>> draco_encode(const std::vector<std::int32_t>& values, int components,
                                            draco::SymbolCodingMethod method) {
  const std::size_t n = static_cast<std::size_t>(components);
  const std::size_t points = values.size() / n;
  try {
    std::vector<std::uint32_t> symbols(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      const std::int32_t v = values[i];
      // Non-negative v: 2 v; negative v: 2 (-v - 1) + 1, computed without overflow.
      symbols[i] =
          v >= 0 ? static_cast<std::uint32_t>(v) << 1 : ((static_cast<std::uint32_t>(-(v + 1))) << 1) | 1u;
    }
    draco::Options options;
    if (method != draco::NUM_SYMBOL_CODING_METHODS) draco::SetSymbolEncodingMethod(&options, method);
    draco::SetSymbolEncodingCompressionLevel(&options, 10);
    draco::EncoderBuffer buffer;
    if (!draco::EncodeSymbols(symbols.data(), static_cast<int>(symbols.size()), components, &options,
                              &buffer)) {
      return fail(ErrorCode::decode, "draco", "Draco's symbol encoder refused the section");
    }
    static constexpr std::uint8_t kHeader[11] = {'D', 'R', 'A', 'C', 'O', 2, 3, 0, 0, 0, 0};
    const std::uint8_t layout[10] = {1, 1, 4, 5, static_cast<std::uint8_t>(components), 0, 0, 1, 0xfe, 1};
    std::vector<std::byte> out;
    out.reserve(sizeof kHeader + 4 + sizeof layout + buffer.size());
    for (auto b : kHeader) out.push_back(std::byte{b});
    for (int k = 0; k < 4; ++k) out.push_back(std::byte{static_cast<std::uint8_t>(points >> (8 * k))});
    for (auto b : layout) out.push_back(std::byte{b});
    const auto* data = reinterpret_cast<const std::byte*>(buffer.data());
    out.insert(out.end(), data, data + buffer.size());
    return out;
  } catch (const std::exception& e) {
    return fail(ErrorCode::decode, "draco", std::string("Draco failed: ") + e.what());
  }
}

// Writes one section: the better of prediction orders 1 and 2, or an empty section.
Result<void> write_section(Writer& w, const Channels& ch, draco::SymbolCodingMethod method,
                           bool common_mode = false) {
  if (ch.count() == 0 || ch.frames < 2) {
    w.u8(0);
    w.u32(0);
    return {};
  }
  std::vector<std::byte> best;
  std::uint8_t best_order = 0;
  for (int order = 1; order <= 2; ++order) {
    auto bytes = draco_encode(residuals(ch, order, common_mode), ch.components, method);
    if (!bytes) return std::unexpected(bytes.error());
    if (best_order == 0 || bytes->size() < best.size()) {
      best = std::move(*bytes);
      best_order = static_cast<std::uint8_t>(order);
    }
  }
  w.u8(best_order);
  w.u32(static_cast<std::uint32_t>(best.size()));
  w.append(best);
  return {};
}

float component(const glm::quat& q, int k) {
  switch (k) {
    case 0:
      return q.x;
    case 1:
      return q.y;
    case 2:
      return q.z;
    default:
      return q.w;
  }
}

Result<void> encode_rotations(Writer& w, const FragmentSource& src, int bits,
                              draco::SymbolCodingMethod method) {
  const std::uint32_t frames = src.frame_count;
  const std::size_t joints = src.joint_count;
  const int max_scale = codec::rotation_scale(bits);
  std::vector<std::uint8_t> modes(joints);
  std::vector<std::uint16_t> scales(joints);
  std::vector<std::int16_t> firsts;
  Channels sections[2];
  sections[0].components = 3;
  sections[1].components = 4;
  sections[0].frames = sections[1].frames = frames;
  std::vector<glm::quat> track(frames);
  std::vector<std::int32_t> quantised(std::size_t{frames} * 4);
  for (std::size_t j = 0; j < joints; ++j) {
    const float precision =
        src.rotation_precision.empty() ? 1.0f : std::clamp(src.rotation_precision[j], 0.0f, 1.0f);
    const int joint_scale = std::min(
        max_scale, std::max(kMinRotationScale,
                            static_cast<int>(std::lround(static_cast<float>(max_scale) * precision))));
    scales[j] = static_cast<std::uint16_t>(joint_scale);
    const float scale = static_cast<float>(joint_scale);
    // Hemisphere continuity along time.
    for (std::uint32_t t = 0; t < frames; ++t) {
      glm::quat q = glm::normalize(src.rotations[std::size_t{t} * joints + j]);
      if (t > 0 && glm::dot(q, track[t - 1]) < 0.0f) q = -q;
      track[t] = q;
    }
    // Drop the component that stays farthest from zero when it stays far enough; its sign is
    // then constant and it is rebuilt from the others with little error amplification.
    int dropped = codec::kModeAllComponents;
    float best_min = 0.0f;
    for (int k = 0; k < 4; ++k) {
      float lo = std::numeric_limits<float>::max();
      for (const auto& q : track) lo = std::min(lo, std::abs(component(q, k)));
      if (lo > best_min) {
        best_min = lo;
        dropped = k;
      }
    }
    if (best_min < kDropComponentMinimum) dropped = codec::kModeAllComponents;
    const int n = dropped == codec::kModeAllComponents ? 4 : 3;
    for (std::uint32_t t = 0; t < frames; ++t) {
      glm::quat q = track[t];
      if (n == 3 && component(q, dropped) < 0.0f) q = -q;
      int slot = 0;
      for (int k = 0; k < 4; ++k) {
        if (k == dropped) continue;
        quantised[std::size_t{t} * 4 + static_cast<std::size_t>(slot++)] =
            static_cast<std::int32_t>(std::lround(std::clamp(component(q, k), -1.0f, 1.0f) * scale));
      }
    }
    bool constant = true;
    for (std::uint32_t t = 1; t < frames && constant; ++t) {
      for (int k = 0; k < n; ++k) {
        if (quantised[std::size_t{t} * 4 + static_cast<std::size_t>(k)] !=
            quantised[static_cast<std::size_t>(k)]) {
          constant = false;
        }
      }
    }
    modes[j] = static_cast<std::uint8_t>(dropped | (constant ? codec::kModeConstant : 0));
    for (int k = 0; k < n; ++k)
      firsts.push_back(static_cast<std::int16_t>(quantised[static_cast<std::size_t>(k)]));
    if (!constant) {
      Channels& s = sections[n == 4 ? 1 : 0];
      for (std::uint32_t t = 0; t < frames; ++t) {
        for (int k = 0; k < n; ++k)
          s.values.push_back(quantised[std::size_t{t} * 4 + static_cast<std::size_t>(k)]);
      }
    }
  }
  for (auto m : modes) w.u8(m);
  for (auto v : scales) w.u16(v);
  for (auto v : firsts) w.u16(static_cast<std::uint16_t>(v));
  for (const auto& s : sections) {
    if (auto ok = write_section(w, s, method); !ok) return ok;
  }
  return {};
}

// Fills `values` (frames x channels) where `valid` is 0 by linear interpolation between the
// neighbouring valid samples of the same channel (held at the ends), so that invalid samples
// cost nearly nothing and cause no spikes. Channels with no valid sample become `fallback`.
std::vector<glm::vec3> fill_invalid(std::span<const glm::vec3> values, std::span<const std::uint8_t> valid,
                                    std::uint32_t frames, std::size_t channels, glm::vec3 fallback) {
  std::vector<glm::vec3> out(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(frames * channels));
  if (valid.empty()) return out;
  const long n = static_cast<long>(frames);
  auto at = [&](long t, std::size_t c) -> glm::vec3& {
    return out[static_cast<std::size_t>(t) * channels + c];
  };
  for (std::size_t c = 0; c < channels; ++c) {
    long prev = -1;
    for (long t = 0; t <= n; ++t) {
      if (t < n && valid[static_cast<std::size_t>(t) * channels + c] == 0) continue;
      // Samples prev + 1 .. t - 1 are invalid; prev and t (when in range) are valid.
      for (long u = prev + 1; u < t; ++u) {
        if (prev >= 0 && t < n) {
          at(u, c) =
              glm::mix(at(prev, c), at(t, c), static_cast<float>(u - prev) / static_cast<float>(t - prev));
        } else if (prev >= 0) {
          at(u, c) = at(prev, c);
        } else if (t < n) {
          at(u, c) = at(t, c);
        } else {
          at(u, c) = fallback;
        }
      }
      prev = t;
    }
  }
  return out;
}

// Quantises `values` on a grid of `step` (0: the fragment's range over 2^bits - 1 levels) and
// writes their position table and section.
Result<void> encode_positions(Writer& w, std::span<const glm::vec3> values,
                              std::span<const std::uint8_t> valid, std::uint32_t frames, std::size_t channels,
                              int bits, float absolute_step, bool common_mode,
                              draco::SymbolCodingMethod method) {
  // The range covers valid samples only; filled-in samples lie inside it.
  glm::vec3 lo{std::numeric_limits<float>::max()};
  glm::vec3 hi{std::numeric_limits<float>::lowest()};
  for (std::size_t i = 0; i < std::size_t{frames} * channels; ++i) {
    if (!valid.empty() && valid[i] == 0) continue;
    const glm::vec3 v = values[i];
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
      return fail(ErrorCode::bad_value, "fragment source", "position is not finite");
    }
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  if (lo.x > hi.x) lo = hi = glm::vec3(0.0f);  // no valid sample at all
  const std::vector<glm::vec3> filled = fill_invalid(values, valid, frames, channels, lo);
  const float levels = static_cast<float>((1 << bits) - 1);
  float step = 0.0f;
  if (absolute_step > 0.0f) {
    // The origin is the grid point at or below the lowest value, so values already on the grid
    // (a C3D's own resolution) stay exact; the step grows where the range needs more levels.
    const glm::vec3 grid_lo = glm::floor(lo / absolute_step) * absolute_step;
    const float range = std::max({hi.x - grid_lo.x, hi.y - grid_lo.y, hi.z - grid_lo.z});
    if (range <= absolute_step * (levels - 1.0f)) {
      lo = grid_lo;
      step = absolute_step;
    }
  }
  if (step == 0.0f) {
    const float range = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    // The step is rounded up slightly so that (hi - lo) / step never exceeds the top level.
    step = range > 0.0f ? range / levels * (1.0f + 4.0f * std::numeric_limits<float>::epsilon()) : 0.0f;
  }
  for (int k = 0; k < 3; ++k) w.f32(lo[k]);
  w.f32(step);
  Channels ch;
  ch.components = 3;
  ch.frames = frames;
  std::vector<std::uint8_t> modes(channels);
  std::vector<std::uint16_t> firsts;
  std::vector<std::int32_t> q(std::size_t{frames} * 3);
  for (std::size_t c = 0; c < channels; ++c) {
    bool constant = true;
    for (std::uint32_t t = 0; t < frames; ++t) {
      for (int k = 0; k < 3; ++k) {
        const float v = filled[std::size_t{t} * channels + c][k];
        const long level = step > 0.0f ? std::lround((v - lo[k]) / step) : 0;
        q[std::size_t{t} * 3 + static_cast<std::size_t>(k)] =
            static_cast<std::int32_t>(std::clamp(level, 0L, static_cast<long>(levels)));
        if (q[std::size_t{t} * 3 + static_cast<std::size_t>(k)] != q[static_cast<std::size_t>(k)])
          constant = false;
      }
    }
    modes[c] = constant ? codec::kModeConstant : 0;
    for (int k = 0; k < 3; ++k) firsts.push_back(static_cast<std::uint16_t>(q[static_cast<std::size_t>(k)]));
    if (!constant) ch.values.insert(ch.values.end(), q.begin(), q.end());
  }
  for (auto m : modes) w.u8(m);
  for (auto v : firsts) w.u16(v);
  return write_section(w, ch, method, common_mode);
}

}  // namespace

Result<std::vector<std::byte>> encode_fragment(const FragmentSource& source, const CodecOptions& options) {
  const std::size_t f = source.frame_count;
  if (f == 0) return fail(ErrorCode::bad_value, "fragment source", "fragment has no frames");
  if (source.rotations.size() < f * source.joint_count ||
      source.translations.size() < f * source.translated_count ||
      source.markers.size() < f * source.marker_count ||
      (!source.marker_valid.empty() && source.marker_valid.size() < f * source.marker_count) ||
      (!source.rotation_precision.empty() && source.rotation_precision.size() < source.joint_count)) {
    return fail(ErrorCode::mismatch, "fragment source", "spans are smaller than frame_count x counts");
  }
  if (options.rotation_bits < codec::kMinBits || options.rotation_bits > codec::kMaxBits ||
      options.position_bits < codec::kMinBits || options.position_bits > codec::kMaxBits) {
    return fail(ErrorCode::bad_value, "codec options",
                "bits must lie in [" + std::to_string(codec::kMinBits) + ", " +
                    std::to_string(codec::kMaxBits) + "]");
  }
  if (!std::isfinite(options.marker_step) || options.marker_step < 0.0f) {
    return fail(ErrorCode::bad_value, "codec options", "marker step must be finite and >= 0");
  }
  // NUM_SYMBOL_CODING_METHODS: Draco's symbol encoder picks the smaller coding.
  const draco::SymbolCodingMethod method =
      options.smallest_symbols ? draco::NUM_SYMBOL_CODING_METHODS : draco::SYMBOL_CODING_TAGGED;
  Writer w;
  for (auto m : codec::kMagic) w.u8(m);
  w.u8(codec::kVersion);
  w.u8(static_cast<std::uint8_t>(options.rotation_bits));
  w.u8(static_cast<std::uint8_t>(options.position_bits));
  w.u8(0);
  w.u32(source.frame_count);
  w.u16(source.joint_count);
  w.u16(source.translated_count);
  w.u16(source.marker_count);
  w.u16(0);
  const Channels empty;
  if (source.joint_count > 0) {
    if (auto ok = encode_rotations(w, source, options.rotation_bits, method); !ok)
      return std::unexpected(ok.error());
  } else {
    (void)write_section(w, empty, method);
    (void)write_section(w, empty, method);
  }
  if (source.translated_count > 0) {
    if (auto ok = encode_positions(w, source.translations, {}, source.frame_count, source.translated_count,
                                   options.position_bits, 0.0f, false, method);
        !ok) {
      return std::unexpected(ok.error());
    }
  } else {
    (void)write_section(w, empty, method);
  }
  if (source.marker_count > 0) {
    const std::size_t samples = f * source.marker_count;
    std::vector<std::uint8_t> mask((samples + 7) / 8, 0);
    for (std::size_t i = 0; i < samples; ++i) {
      const bool ok = source.marker_valid.empty() || source.marker_valid[i] != 0;
      if (ok) mask[i / 8] = static_cast<std::uint8_t>(mask[i / 8] | (1u << (i % 8)));
    }
    for (auto b : mask) w.u8(b);
    if (auto ok =
            encode_positions(w, source.markers, source.marker_valid, source.frame_count, source.marker_count,
                             options.position_bits, options.marker_step, true, method);
        !ok) {
      return std::unexpected(ok.error());
    }
  } else {
    (void)write_section(w, empty, method);
  }
  return std::move(w.bytes());
}

std::vector<float> rotation_precision_from_skeleton(const Skeleton& skeleton) {
  const std::size_t n = skeleton.joint_count();
  // Longest bone path from each joint down to a descendant joint or end site; children come
  // after their parents, so one backward pass accumulates it.
  std::vector<float> lever(n, 0.0f);
  for (const auto& site : skeleton.end_sites) {
    if (site.parent >= 0 && static_cast<std::size_t>(site.parent) < n) {
      auto& l = lever[static_cast<std::size_t>(site.parent)];
      l = std::max(l, glm::length(site.offset));
    }
  }
  for (std::size_t j = n; j-- > 1;) {
    const std::int16_t parent = skeleton.parents[j];
    if (parent < 0 || static_cast<std::size_t>(parent) >= j) continue;
    auto& l = lever[static_cast<std::size_t>(parent)];
    l = std::max(l, lever[j] + glm::length(skeleton.offsets[j]));
  }
  const float largest = n == 0 ? 0.0f : *std::max_element(lever.begin(), lever.end());
  std::vector<float> precision(n, 1.0f);
  if (largest <= 0.0f) return precision;
  for (std::size_t j = 0; j < n; ++j)
    precision[j] = std::clamp(std::pow(lever[j] / largest, kLeverExponent), 0.01f, 1.0f);
  return precision;
}

}  // namespace signcom::packer
