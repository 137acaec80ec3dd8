// C3D reader: the header block, the parameter section and the 3D point samples (analog samples are
// skipped). Facts about the format follow the C3D.ORG user guide: 512-byte blocks numbered from 1,
// header word 1 holds the parameter block number (byte 0) and the key 0x50 (byte 1), the parameter
// header's byte 2 the length of the parameter section in blocks and byte 3 the processor type (84
// Intel, 85 DEC, 86 SGI/MIPS), and each 3D frame stores per point x, y, z and a residual/camera
// word, then the frame's analog samples, all in the same storage (scaled int16 when POINT:SCALE > 0,
// float when it is negative).

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "c3d_bytes.h"
#include "c3d_params.h"
#include "signcom/import/c3d.h"

namespace signcom::import {

using c3d_detail::c3d_where;
using c3d_detail::C3dBytes;
using c3d_detail::C3dParameter;
using c3d_detail::C3dParameters;

std::string_view to_string(C3dProcessor p) {
  switch (p) {
    case C3dProcessor::intel:
      return "intel";
    case C3dProcessor::dec:
      return "dec";
    case C3dProcessor::mips:
      return "mips";
  }
  return "unknown";
}

namespace {

constexpr std::size_t kBlock = 512;
constexpr std::uint8_t kKey = 0x50;

// Header fields (byte offsets in block 1), read once the processor type is known.
struct Header {
  std::uint16_t point_count = 0;       // word 2
  std::uint16_t analog_per_frame = 0;  // word 3: analog measurements per 3D frame, all channels
  std::uint16_t first_frame = 0;       // word 4
  std::uint16_t last_frame = 0;        // word 5
  float scale = 0.0f;                  // words 7-8
  std::uint16_t data_start = 0;        // word 9
  std::uint16_t analog_samples = 0;    // word 10: analog samples per 3D frame, per channel
  float frame_rate = 0.0f;             // words 11-12
};

Header read_header(const C3dBytes& b) {
  Header h;
  h.point_count = b.u16(2);
  h.analog_per_frame = b.u16(4);
  h.first_frame = b.u16(6);
  h.last_frame = b.u16(8);
  h.scale = b.f32(12);
  h.data_start = b.u16(16);
  h.analog_samples = b.u16(18);
  h.frame_rate = b.f32(20);
  return h;
}

// The values that govern the 3D data: the header's, overridden by the parameters when present.
struct Layout {
  std::uint32_t points = 0;
  std::uint64_t analog_per_frame = 0;
  std::uint32_t first_frame = 1;
  std::uint32_t frames = 0;
  float scale = 1.0f;  // signed: negative means float storage
  float rate = 0.0f;
  std::uint32_t data_start = 0;  // block number, from 1
};

Result<Layout> read_layout(const C3dBytes& b, const Header& h, const C3dParameters& params,
                           std::string_view source) {
  using c3d_detail::c3d_parameter_count;
  using c3d_detail::c3d_parameter_float;
  Layout l;
  l.points = h.point_count;
  l.scale = h.scale;
  l.rate = h.frame_rate;
  l.data_start = h.data_start;
  l.first_frame = h.first_frame;
  l.frames = h.last_frame >= h.first_frame ? std::uint32_t{h.last_frame} - h.first_frame + 1u : 0u;
  if (const C3dParameter* p = params.find("POINT", "USED")) {
    auto v = c3d_parameter_count(b, *p, source);
    if (!v) return std::unexpected(v.error());
    l.points = *v;
  }
  if (const C3dParameter* p = params.find("POINT", "SCALE")) {
    auto v = c3d_parameter_float(b, *p, source);
    if (!v) return std::unexpected(v.error());
    l.scale = *v;
  }
  if (const C3dParameter* p = params.find("POINT", "RATE")) {
    auto v = c3d_parameter_float(b, *p, source);
    if (!v) return std::unexpected(v.error());
    l.rate = *v;
  }
  // POINT:DATA_START overrides the header's word 9 unless it is 0: the PhoeniX files of c3d.org
  // sample13 store 0 there and the block number in the header only (the Python reader `c3d` reads
  // the header's).
  if (const C3dParameter* p = params.find("POINT", "DATA_START")) {
    auto v = c3d_parameter_count(b, *p, source);
    if (!v) return std::unexpected(v.error());
    if (*v != 0) l.data_start = *v;
  }
  // The header's frame numbers are 16-bit; POINT:FRAMES counts the frames when the header holds none.
  if (const C3dParameter* p = params.find("POINT", "FRAMES"); p != nullptr && l.frames == 0) {
    auto v = c3d_parameter_count(b, *p, source);
    if (!v) return std::unexpected(v.error());
    l.frames = *v;
  }
  if (!std::isfinite(l.scale) || l.scale == 0.0f) {
    return fail(ErrorCode::bad_value, c3d_where(source, 12),
                strfmt("POINT:SCALE is {}, expected a finite non-zero number", l.scale));
  }
  if (!std::isfinite(l.rate) || !(l.rate > 0.0f)) {
    return fail(ErrorCode::bad_value, c3d_where(source, 20),
                strfmt("POINT:RATE is {}, expected a positive frame rate", l.rate));
  }
  if (l.data_start == 0) {
    return fail(ErrorCode::bad_value, c3d_where(source, 16),
                "found data start block 0 in the header and no POINT:DATA_START other than 0, expected a "
                "block number from 1 in either");
  }
  // Analog samples per 3D frame: ANALOG:USED channels times the rate ratio, else the header's total.
  l.analog_per_frame = h.analog_per_frame;
  const C3dParameter* used = params.find("ANALOG", "USED");
  const C3dParameter* analog_rate = params.find("ANALOG", "RATE");
  if (used != nullptr) {
    auto channels = c3d_parameter_count(b, *used, source);
    if (!channels) return std::unexpected(channels.error());
    std::uint64_t ratio = h.analog_samples;
    if (*channels > 0 && analog_rate != nullptr) {
      auto r = c3d_parameter_float(b, *analog_rate, source);
      if (!r) return std::unexpected(r.error());
      const double q = static_cast<double>(*r) / static_cast<double>(l.rate);
      if (!(q >= 0.0) || q > 65535.0 || std::abs(q - std::round(q)) > 1e-3) {
        return fail(ErrorCode::unsupported, c3d_where(source, analog_rate->data_offset),
                    strfmt("ANALOG:RATE {} over POINT:RATE {} is {}, expected a whole number of analog "
                           "samples per frame",
                           *r, l.rate, q));
      }
      ratio = static_cast<std::uint64_t>(std::llround(q));
    }
    l.analog_per_frame = std::uint64_t{*channels} * ratio;
  }
  return l;
}

// Decodes the 4th word of a sample: < 0 means invalid (returns -1); otherwise the residual is its
// low byte times |scale| (the high byte is the camera mask). Float storage holds the word's value as
// a float.
float residual_of(float word, float abs_scale) {
  if (!(word >= 0.0f)) return -1.0f;  // Negative or NaN.
  const std::uint32_t w = word >= 32767.0f ? 32767u : static_cast<std::uint32_t>(word);
  return static_cast<float>(w & 0xffu) * abs_scale;
}

Result<void> read_points(const C3dBytes& b, const Layout& l, std::string_view source, C3dFile& out) {
  const bool real = l.scale < 0.0f;
  const std::size_t word = real ? 4 : 2;
  const std::uint64_t frame_words = std::uint64_t{l.points} * 4u + l.analog_per_frame;
  const std::uint64_t frame_bytes = frame_words * word;
  const std::uint64_t data_offset = (std::uint64_t{l.data_start} - 1u) * kBlock;
  const std::uint64_t size = b.size();
  if (l.frames > 0 && frame_bytes > 0) {
    const std::uint64_t available = data_offset <= size ? size - data_offset : 0;
    const std::uint64_t complete = available / frame_bytes;
    if (complete < l.frames) {
      return fail(ErrorCode::truncated, c3d_where(source, data_offset + complete * frame_bytes),
                  strfmt("found the end of the file (size {}) in frame {} of {} ({} bytes per frame from "
                         "DATA_START block {}), expected {} bytes",
                         size, complete + 1, l.frames, frame_bytes, l.data_start,
                         data_offset + l.frames * frame_bytes));
    }
  }
  MarkerSet& m = out.markers;
  m.frame_count = l.frames;
  m.rate = static_cast<double>(l.rate);
  const std::size_t samples = std::size_t{l.frames} * l.points;
  m.positions.assign(samples, glm::vec3(0.0f));
  m.valid.assign(samples, 0);
  out.residuals.assign(samples, -1.0f);
  if (l.points == 0) return {};
  const float abs_scale = std::abs(l.scale);
  for (std::size_t f = 0; f < l.frames; ++f) {
    std::size_t at = static_cast<std::size_t>(data_offset + f * frame_bytes);
    for (std::size_t p = 0; p < l.points; ++p, at += 4 * word) {
      const std::size_t i = f * l.points + p;
      glm::vec3 v;
      float last;
      if (real) {
        v = {b.f32(at), b.f32(at + 4), b.f32(at + 8)};
        last = b.f32(at + 12);
      } else {
        v = glm::vec3(b.i16(at), b.i16(at + 2), b.i16(at + 4)) * l.scale;
        last = b.i16(at + 6);
      }
      const float residual = residual_of(last, abs_scale);
      if (residual < 0.0f || !std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) continue;
      m.positions[i] = v;
      m.valid[i] = 1;
      out.residuals[i] = residual;
    }
  }
  return {};
}

Result<std::vector<std::string>> read_labels(const C3dBytes& b, const C3dParameters& params,
                                             std::uint32_t points, std::string_view source) {
  std::vector<std::string> labels;
  for (int k = 1; labels.size() < points; ++k) {
    const std::string name = k == 1 ? std::string("LABELS") : strfmt("LABELS{}", k);
    const C3dParameter* p = params.find("POINT", name);
    if (p == nullptr) break;
    auto more = c3d_detail::c3d_parameter_strings(b, *p, source);
    if (!more) return std::unexpected(more.error());
    for (std::string& s : *more) labels.push_back(std::move(s));
  }
  if (labels.size() > points) labels.resize(points);
  // Points without a label get "POINT<n>" (n from 1), so that every marker has a name.
  while (labels.size() < points) labels.push_back(strfmt("POINT{}", labels.size() + 1));
  return labels;
}

}  // namespace

Result<C3dFile> read_c3d(std::span<const std::byte> bytes, std::string_view source) {
  C3dBytes b(bytes, C3dProcessor::intel);
  if (!b.has(0, kBlock)) {
    return fail(ErrorCode::truncated, c3d_where(source, 0),
                strfmt("found {} bytes, expected at least the 512-byte header block", bytes.size()));
  }
  if (b.u8(1) != kKey) {
    return fail(ErrorCode::bad_magic, c3d_where(source, 1),
                strfmt("found key byte {}, expected 80 (0x50, C3D)", b.u8(1)));
  }
  const std::uint8_t param_block = b.u8(0);
  if (param_block == 0) {
    return fail(ErrorCode::bad_value, c3d_where(source, 0),
                "found parameter block number 0, expected a block number from 1");
  }
  const std::size_t param_offset = (std::size_t{param_block} - 1u) * kBlock;
  if (!b.has(param_offset, 4)) {
    return fail(ErrorCode::out_of_bounds, c3d_where(source, 0),
                strfmt("parameter block {} starts at byte {}, past the end of the file (size {})",
                       param_block, param_offset, bytes.size()));
  }
  C3dFile out;
  switch (b.u8(param_offset + 3)) {
    case 84:
      out.processor = C3dProcessor::intel;
      break;
    case 85:
      out.processor = C3dProcessor::dec;
      break;
    case 86:
      out.processor = C3dProcessor::mips;
      break;
    default:
      return fail(ErrorCode::bad_value, c3d_where(source, param_offset + 3),
                  strfmt("found processor type {}, expected 84 (Intel), 85 (DEC) or 86 (SGI/MIPS)",
                         b.u8(param_offset + 3)));
  }
  b.set_processor(out.processor);
  const Header header = read_header(b);
  // A block count of 0 says nothing: the records are then read up to the end of the file.
  const std::size_t param_blocks = b.u8(param_offset + 2);
  const std::size_t param_end = param_blocks == 0 ? bytes.size() : param_offset + param_blocks * kBlock;
  auto params = c3d_detail::parse_c3d_parameters(b, param_offset + 4, param_end, source);
  if (!params) return std::unexpected(params.error());
  auto layout = read_layout(b, header, *params, source);
  if (!layout) return std::unexpected(layout.error());

  out.real_storage = layout->scale < 0.0f;
  out.scale = std::abs(layout->scale);
  out.first_frame = layout->first_frame;
  // last_frame is first_frame + frames - 1 (first_frame when there are none), capped at 2^32-1.
  const std::uint64_t last =
      std::uint64_t{layout->first_frame} + layout->frames - (layout->frames > 0 ? 1u : 0u);
  out.last_frame =
      static_cast<std::uint32_t>(std::min<std::uint64_t>(last, std::numeric_limits<std::uint32_t>::max()));
  if (layout->analog_per_frame > std::numeric_limits<std::uint32_t>::max()) {
    return fail(
        ErrorCode::bad_value, c3d_where(source, 4),
        strfmt("found {} analog samples per frame, expected at most 2^32-1", layout->analog_per_frame));
  }
  out.analog_per_frame = static_cast<std::uint32_t>(layout->analog_per_frame);
  if (const C3dParameter* p = params->find("POINT", "UNITS"); p != nullptr && p->type == -1) {
    auto units = c3d_detail::c3d_parameter_strings(b, *p, source);
    if (!units) return std::unexpected(units.error());
    if (!units->empty()) out.units = units->front();
  }
  auto labels = read_labels(b, *params, layout->points, source);
  if (!labels) return std::unexpected(labels.error());
  out.markers.labels = std::move(*labels);
  if (auto r = read_points(b, *layout, source, out); !r) return std::unexpected(r.error());
  return out;
}

Result<C3dFile> read_c3d_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::io, path.string(), "cannot open the file for reading");
  std::vector<std::byte> bytes;
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end < 0) return fail(ErrorCode::io, path.string(), "cannot find the size of the file");
  in.seekg(0, std::ios::beg);
  bytes.resize(static_cast<std::size_t>(end));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()))) {
    return fail(ErrorCode::io, path.string(), strfmt("read fewer than {} bytes", bytes.size()));
  }
  return read_c3d(bytes, path.string());
}

}  // namespace signcom::import
