// C3D writer (see c3d_writer.h). Layout: block 1 header, blocks 2.. parameters, then frames of
// POINT:USED x (x, y, z, residual word) int16.

#include "c3d_writer.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace signcom::synth {
namespace {

constexpr std::size_t kBlock = 512;

void put_u8(std::vector<std::byte>& b, std::uint8_t v) {
  b.push_back(static_cast<std::byte>(v));
}
void put_i16(std::vector<std::byte>& b, std::int16_t v) {
  const auto u = static_cast<std::uint16_t>(v);
  put_u8(b, static_cast<std::uint8_t>(u & 0xFFu));
  put_u8(b, static_cast<std::uint8_t>(u >> 8));
}
void put_f32(std::vector<std::byte>& b, float v) {
  const auto u = std::bit_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) put_u8(b, static_cast<std::uint8_t>((u >> (8 * i)) & 0xFFu));
}
void set_i16(std::vector<std::byte>& b, std::size_t at, std::int16_t v) {
  const auto u = static_cast<std::uint16_t>(v);
  b[at] = static_cast<std::byte>(u & 0xFFu);
  b[at + 1] = static_cast<std::byte>(u >> 8);
}

// Parameter section writer: groups and parameters with their "offset to next" fields.
struct ParamWriter {
  std::vector<std::byte> b;
  std::size_t last_next = 0;  // position of the previous item's offset field
  bool has_last = false;

  void begin_item(std::string_view name, std::int8_t id) {
    put_u8(b, static_cast<std::uint8_t>(name.size()));
    put_u8(b, static_cast<std::uint8_t>(id));
    for (char c : name) put_u8(b, static_cast<std::uint8_t>(c));
    last_next = b.size();
    has_last = true;
    put_i16(b, 0);  // patched by the next item
  }
  void end_item(std::string_view desc) {
    put_u8(b, static_cast<std::uint8_t>(desc.size()));
    for (char c : desc) put_u8(b, static_cast<std::uint8_t>(c));
  }
  void link_next() {
    if (has_last) set_i16(b, last_next, static_cast<std::int16_t>(b.size() - last_next));
  }
  void group(std::string_view name, std::int8_t id, std::string_view desc) {
    link_next();
    begin_item(name, static_cast<std::int8_t>(-id));
    end_item(desc);
  }
  void header(std::string_view name, std::int8_t group, std::int8_t type,
              std::span<const std::uint8_t> dims) {
    link_next();
    begin_item(name, group);
    put_u8(b, static_cast<std::uint8_t>(type));
    put_u8(b, static_cast<std::uint8_t>(dims.size()));
    for (std::uint8_t d : dims) put_u8(b, d);
  }
  void i16(std::string_view name, std::int8_t group, std::int16_t v, std::string_view desc) {
    header(name, group, 2, {});
    put_i16(b, v);
    end_item(desc);
  }
  void i16_array(std::string_view name, std::int8_t group, std::span<const std::int16_t> v,
                 std::string_view desc) {
    const std::uint8_t dims[1] = {static_cast<std::uint8_t>(v.size())};
    header(name, group, 2, dims);
    for (std::int16_t x : v) put_i16(b, x);
    end_item(desc);
  }
  void f32(std::string_view name, std::int8_t group, float v, std::string_view desc) {
    header(name, group, 4, {});
    put_f32(b, v);
    end_item(desc);
  }
  void chars(std::string_view name, std::int8_t group, std::span<const std::string> values,
             std::uint8_t width, std::string_view desc) {
    if (values.size() == 1 && width == 0) {
      const std::uint8_t dims[1] = {static_cast<std::uint8_t>(values[0].size())};
      header(name, group, -1, dims);
      for (char c : values[0]) put_u8(b, static_cast<std::uint8_t>(c));
    } else {
      const std::uint8_t dims[2] = {width, static_cast<std::uint8_t>(values.size())};
      header(name, group, -1, dims);
      for (const std::string& v : values)
        for (std::size_t i = 0; i < width; ++i)
          put_u8(b, static_cast<std::uint8_t>(i < v.size() ? v[i] : ' '));
    }
    end_item(desc);
  }
};

}  // namespace

std::vector<std::byte> c3d_bytes(const MarkerSet& ms, std::span<const float> residuals) {
  const std::size_t nm = ms.marker_count();
  assert(nm > 0 && nm < 256 && ms.frame_count > 0 && ms.frame_count < 32768);
  const float rate = static_cast<float>(ms.rate);

  // Parameters; DATA_START is patched once the section's size is known.
  ParamWriter pw;
  pw.group("POINT", 1, "3-D point parameters");
  pw.i16("USED", 1, static_cast<std::int16_t>(nm), "Number of 3-D points");
  pw.f32("SCALE", 1, kC3dScale, "3-D scale factor (mm per integer step)");
  pw.f32("RATE", 1, rate, "3-D frame rate (Hz)");
  pw.i16("DATA_START", 1, 0, "Number of the first block of 3-D and analog data");
  const std::size_t data_start_at =
      pw.b.size() - 1 - std::string_view("Number of the first block of 3-D and analog data").size() - 2;
  pw.i16("FRAMES", 1, static_cast<std::int16_t>(ms.frame_count), "Number of frames");
  std::uint8_t width = 4;
  for (const std::string& l : ms.labels)
    width = std::max<std::uint8_t>(width, static_cast<std::uint8_t>(std::min<std::size_t>(l.size(), 32)));
  pw.chars("LABELS", 1, ms.labels, width, "Point labels");
  std::vector<std::string> descs(nm, "face marker");
  pw.chars("DESCRIPTIONS", 1, descs, 11, "Point descriptions");
  const std::string units[1] = {"mm"};
  pw.chars("UNITS", 1, units, 0, "Point units");
  pw.group("ANALOG", 2, "Analog parameters");
  pw.i16("USED", 2, 0, "Number of analog channels");
  pw.f32("RATE", 2, 0.0f, "Analog sample rate");
  pw.group("TRIAL", 3, "Trial parameters");
  const std::int16_t start_field[2] = {1, 0};
  const std::int16_t end_field[2] = {static_cast<std::int16_t>(ms.frame_count), 0};
  pw.i16_array("ACTUAL_START_FIELD", 3, start_field, "First frame (low word, high word)");
  pw.i16_array("ACTUAL_END_FIELD", 3, end_field, "Last frame (low word, high word)");
  // The last item's offset stays 0: the end of the parameter list.

  const std::size_t param_bytes = 4 + pw.b.size();
  const std::size_t param_blocks = (param_bytes + kBlock - 1) / kBlock;
  const std::size_t data_block = 2 + param_blocks;
  set_i16(pw.b, data_start_at, static_cast<std::int16_t>(data_block));

  std::vector<std::byte> out(kBlock, std::byte{0});
  // Header (16-bit words, 1-based in the standard).
  out[0] = std::byte{2};
  out[1] = std::byte{0x50};
  set_i16(out, 2, static_cast<std::int16_t>(nm));
  set_i16(out, 4, 0);                                          // analog measurements per frame
  set_i16(out, 6, 1);                                          // first frame
  set_i16(out, 8, static_cast<std::int16_t>(ms.frame_count));  // last frame
  set_i16(out, 10, 10);                                        // max interpolation gap
  {
    const auto u = std::bit_cast<std::uint32_t>(kC3dScale);
    for (int i = 0; i < 4; ++i)
      out[12 + static_cast<std::size_t>(i)] = static_cast<std::byte>((u >> (8 * i)) & 0xFFu);
  }
  set_i16(out, 16, static_cast<std::int16_t>(data_block));
  set_i16(out, 18, 0);  // analog samples per frame
  {
    const auto u = std::bit_cast<std::uint32_t>(rate);
    for (int i = 0; i < 4; ++i)
      out[20 + static_cast<std::size_t>(i)] = static_cast<std::byte>((u >> (8 * i)) & 0xFFu);
  }
  // Parameter section: 4-byte header (processor type 84 = Intel).
  put_u8(out, 1);
  put_u8(out, 0x50);
  put_u8(out, static_cast<std::uint8_t>(param_blocks));
  put_u8(out, 84);
  out.insert(out.end(), pw.b.begin(), pw.b.end());
  out.resize((data_block - 1) * kBlock, std::byte{0});
  // Frames.
  out.reserve(out.size() + std::size_t{ms.frame_count} * nm * 8);
  for (std::uint32_t f = 0; f < ms.frame_count; ++f) {
    for (std::size_t m = 0; m < nm; ++m) {
      const std::size_t k = std::size_t{f} * nm + m;
      const bool valid = ms.valid[k] != 0 && (k >= residuals.size() || residuals[k] >= 0.0f);
      if (!valid) {
        put_i16(out, 0);
        put_i16(out, 0);
        put_i16(out, 0);
        put_i16(out, -1);
        continue;
      }
      for (int i = 0; i < 3; ++i) {
        const float v = std::round(ms.positions[k][i] / kC3dScale);
        put_i16(out, static_cast<std::int16_t>(std::clamp(v, -32767.0f, 32767.0f)));
      }
      const float r = k < residuals.size() ? residuals[k] : 0.0f;
      put_i16(out, static_cast<std::int16_t>(std::clamp(std::round(r / kC3dScale), 0.0f, 255.0f)));
    }
  }
  // Pad the last block.
  out.resize((out.size() + kBlock - 1) / kBlock * kBlock, std::byte{0});
  return out;
}

}  // namespace signcom::synth
