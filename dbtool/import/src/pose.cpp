// pose-format reader (docs/pose-import.md, "The file"). Little-endian throughout:
//   header: f32 version; u16 width, height, depth; u16 component count; per component: str name,
//           str format, u16 points, limbs, colours; points x str; limbs x (u16 from, u16 to);
//           colours x (u16 r, g, b). A str is a u16 byte length then that many UTF-8 bytes.
//   body 0.1: u16 fps, u16 frames (0 from 65535 frames on; pose-format derives the count from the
//             bytes left, and so does this reader, refusing fewer than announced), u16 people;
//   body 0.2: f32 fps, u32 frames, u16 people;
//   then frames x people x points x dims f32 coordinates, then frames x people x points f32
//   confidences.
#include "signcom/import/pose.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "signcom/core/strfmt.h"

namespace signcom::import {

namespace {

// Sanity bounds: far above any real file (Holistic has 543 points), low enough that a garbled count
// is refused before it is multiplied into an allocation.
constexpr std::uint32_t kMaxComponents = 64;
constexpr std::uint32_t kMaxPoints = 8192;
constexpr std::uint32_t kMaxPeople = 64;

class Cursor {
 public:
  Cursor(std::span<const std::byte> bytes, std::string_view source) : bytes_(bytes), source_(source) {}

  std::size_t offset() const { return offset_; }
  std::size_t left() const { return bytes_.size() - offset_; }
  std::string where(std::size_t at) const { return strfmt("{}@byte {}", source_, at); }
  std::string where() const { return where(offset_); }

  Result<std::uint16_t> u16(std::string_view what) {
    if (left() < 2) return truncated(what, 2);
    const auto v = static_cast<std::uint16_t>(byte(0) | (byte(1) << 8));
    offset_ += 2;
    return v;
  }
  Result<std::uint32_t> u32(std::string_view what) {
    if (left() < 4) return truncated(what, 4);
    const std::uint32_t v = byte(0) | (byte(1) << 8) | (byte(2) << 16) | (std::uint32_t{byte(3)} << 24);
    offset_ += 4;
    return v;
  }
  Result<float> f32(std::string_view what) {
    auto bits = u32(what);
    if (!bits) return std::unexpected(bits.error());
    return std::bit_cast<float>(*bits);
  }
  Result<std::string> str(std::string_view what) {
    const std::size_t at = offset_;
    auto n = u16(what);
    if (!n) return std::unexpected(n.error());
    if (left() < *n) {
      offset_ = at;
      return fail(ErrorCode::truncated, where(at),
                  strfmt("{}: a string of {} bytes, but only {} bytes are left", what, *n, left() - 2));
    }
    std::string s(reinterpret_cast<const char*>(bytes_.data() + offset_), *n);
    offset_ += *n;
    return s;
  }
  // n little-endian f32 values into out (which holds n).
  void f32_array(float* out, std::size_t n) {
    if (n == 0) return;  // out may be null (an empty vector): memcpy must not see it
    if constexpr (std::endian::native == std::endian::little) {
      std::memcpy(out, bytes_.data() + offset_, n * 4);
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t v = 0;
        for (int k = 3; k >= 0; --k)
          v = (v << 8) | std::to_integer<std::uint32_t>(bytes_[offset_ + i * 4 + k]);
        out[i] = std::bit_cast<float>(v);
      }
    }
    offset_ += n * 4;
  }

 private:
  std::uint32_t byte(std::size_t k) const { return std::to_integer<std::uint32_t>(bytes_[offset_ + k]); }
  std::unexpected<Error> truncated(std::string_view what, std::size_t need) const {
    return fail(ErrorCode::truncated, where(),
                strfmt("the file ends inside {} ({} bytes needed, {} left)", what, need, left()));
  }

  std::span<const std::byte> bytes_;
  std::string_view source_;
  std::size_t offset_ = 0;
};

// Printable form of a stored name for an error message: bytes outside printable ASCII as \xNN.
std::string printable(std::string_view s) {
  std::string out;
  for (unsigned char c : s) {
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out.push_back(static_cast<char>(c));
    } else {
      out += strfmt("\\x{:02x}", static_cast<unsigned>(c));
    }
  }
  return out;
}

Result<PoseComponent> read_component(Cursor& in, std::uint32_t index) {
  PoseComponent c;
  auto name = in.str(strfmt("the name of component {}", index));
  if (!name) return std::unexpected(name.error());
  c.name = std::move(*name);
  const std::size_t format_at = in.offset();
  auto format = in.str(strfmt("the point format of component '{}'", printable(c.name)));
  if (!format) return std::unexpected(format.error());
  c.format = std::move(*format);
  if (c.format != "XYC" && c.format != "XYZC") {
    return fail(ErrorCode::unsupported, in.where(format_at),
                strfmt("component '{}' has point format '{}'; expected XYC or XYZC", printable(c.name),
                       printable(c.format)));
  }
  const std::size_t counts_at = in.offset();
  auto points = in.u16("a component's point count");
  if (!points) return std::unexpected(points.error());
  auto limbs = in.u16("a component's limb count");
  if (!limbs) return std::unexpected(limbs.error());
  auto colors = in.u16("a component's colour count");
  if (!colors) return std::unexpected(colors.error());
  if (*points == 0) {
    return fail(ErrorCode::bad_value, in.where(counts_at),
                strfmt("component '{}' declares 0 points", printable(c.name)));
  }
  // Each point name is at least 2 bytes, each limb 4, each colour 6: refuse counts the file cannot hold.
  const std::size_t least = std::size_t{*points} * 2 + std::size_t{*limbs} * 4 + std::size_t{*colors} * 6;
  if (least > in.left()) {
    return fail(ErrorCode::truncated, in.where(counts_at),
                strfmt("component '{}' declares {} points, {} limbs and {} colours: at least {} bytes, "
                       "but {} are left",
                       printable(c.name), *points, *limbs, *colors, least, in.left()));
  }
  c.points.reserve(*points);
  for (std::uint32_t i = 0; i < *points; ++i) {
    auto p = in.str(strfmt("point name {} of component '{}'", i, printable(c.name)));
    if (!p) return std::unexpected(p.error());
    c.points.push_back(std::move(*p));
  }
  c.limbs.reserve(*limbs);
  for (std::uint32_t i = 0; i < *limbs; ++i) {
    const std::size_t limb_at = in.offset();
    auto from = in.u16("a limb");
    if (!from) return std::unexpected(from.error());
    auto to = in.u16("a limb");
    if (!to) return std::unexpected(to.error());
    if (*from >= *points || *to >= *points) {
      return fail(ErrorCode::out_of_bounds, in.where(limb_at),
                  strfmt("limb {} of component '{}' joins points {} and {}; the component has {} points", i,
                         printable(c.name), *from, *to, *points));
    }
    c.limbs.push_back({*from, *to});
  }
  c.colors.reserve(*colors);
  for (std::uint32_t i = 0; i < *colors; ++i) {
    PoseColor col;
    for (std::uint16_t* ch : {&col.r, &col.g, &col.b}) {
      auto v = in.u16("a colour");
      if (!v) return std::unexpected(v.error());
      *ch = *v;
    }
    c.colors.push_back(col);
  }
  return c;
}

}  // namespace

const PoseComponent* PoseFile::find(std::string_view name) const {
  for (const auto& c : components) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

glm::vec3 PoseFile::point(std::uint32_t f, std::uint32_t p, std::uint32_t k) const {
  const std::size_t base = ((std::size_t{f} * people_count + p) * point_count + k) * dims;
  return {data[base], data[base + 1], dims > 2 ? data[base + 2] : 0.0f};
}

float PoseFile::point_confidence(std::uint32_t f, std::uint32_t p, std::uint32_t k) const {
  return confidence[(std::size_t{f} * people_count + p) * point_count + k];
}

Result<PoseFile> read_pose(std::span<const std::byte> bytes, std::string_view source) {
  Cursor in(bytes, source);
  PoseFile out;
  auto version = in.f32("the version");
  if (!version) return std::unexpected(version.error());
  const bool v01 = std::fabs(*version - 0.1f) < 1e-4f;
  const bool v02 = std::fabs(*version - 0.2f) < 1e-4f;
  if (!v01 && !v02) {
    return fail(ErrorCode::bad_version, in.where(0),
                strfmt("version {}; this reader knows pose-format 0.1 and 0.2", *version));
  }
  out.version = v01 ? 0.1f : 0.2f;
  for (std::uint16_t* d : {&out.width, &out.height, &out.depth}) {
    auto v = in.u16("the dimensions");
    if (!v) return std::unexpected(v.error());
    *d = *v;
  }
  const std::size_t count_at = in.offset();
  auto components = in.u16("the component count");
  if (!components) return std::unexpected(components.error());
  if (*components == 0 || *components > kMaxComponents) {
    return fail(ErrorCode::bad_value, in.where(count_at),
                strfmt("{} components; expected 1 to {}", *components, kMaxComponents));
  }
  for (std::uint32_t i = 0; i < *components; ++i) {
    const std::size_t at = in.offset();
    auto c = read_component(in, i);
    if (!c) return std::unexpected(c.error());
    const std::uint32_t dims = static_cast<std::uint32_t>(c->format.size()) - 1;
    if (out.dims == 0) {
      out.dims = dims;
    } else if (dims != out.dims) {
      return fail(ErrorCode::unsupported, in.where(at),
                  strfmt("component '{}' has {} dimensions, the ones before it {}", printable(c->name), dims,
                         out.dims));
    }
    c->first_point = out.point_count;
    out.point_count += static_cast<std::uint32_t>(c->points.size());
    if (out.point_count > kMaxPoints) {
      return fail(ErrorCode::bad_value, in.where(at),
                  strfmt("more than {} points in all components", kMaxPoints));
    }
    out.components.push_back(std::move(*c));
  }

  const std::size_t body_at = in.offset();
  std::uint64_t frames = 0;
  std::uint16_t stored_frames_v01 = 0;
  if (v01) {
    auto fps = in.u16("the frame rate");
    if (!fps) return std::unexpected(fps.error());
    auto stored_frames = in.u16("the frame count");
    if (!stored_frames) return std::unexpected(stored_frames.error());
    out.fps = static_cast<float>(*fps);
    stored_frames_v01 = *stored_frames;
  } else {
    auto fps = in.f32("the frame rate");
    if (!fps) return std::unexpected(fps.error());
    auto stored_frames = in.u32("the frame count");
    if (!stored_frames) return std::unexpected(stored_frames.error());
    out.fps = *fps;
    frames = *stored_frames;
  }
  if (!std::isfinite(out.fps) || out.fps <= 0.0f || out.fps > 10000.0f) {
    return fail(ErrorCode::bad_value, in.where(body_at),
                strfmt("frame rate {}; expected 0 < fps <= 10000", out.fps));
  }
  const std::size_t people_at = in.offset();
  auto people = in.u16("the people count");
  if (!people) return std::unexpected(people.error());
  if (*people == 0 || *people > kMaxPeople) {
    return fail(ErrorCode::bad_value, in.where(people_at),
                strfmt("{} people; expected 1 to {}", *people, kMaxPeople));
  }
  out.people_count = *people;
  const std::uint64_t per_frame = std::uint64_t{out.people_count} * out.point_count * (out.dims + 1) * 4;
  const std::size_t data_at = in.offset();
  if (v01) {
    // pose-format 0.1 stores the frame count in 16 bits, which long videos overflow; its own reader
    // takes the count from the size of the body, and so does this one.
    frames = in.left() / per_frame;
    // Its writer stores the true count, or 0 from 65535 frames on, and writes whole frames: a body
    // shorter than the stored count or ending inside a frame has lost its end (read as it is, its
    // confidences would be the coordinates of later frames).
    if ((stored_frames_v01 != 0 && frames < stored_frames_v01) || in.left() % per_frame != 0) {
      return fail(ErrorCode::truncated, in.where(data_at),
                  strfmt("{} bytes of data are left: not whole frames of {} people x {} points ({} bytes "
                         "each) up to the {} frames the header announces (0: unknown)",
                         in.left(), out.people_count, out.point_count, per_frame, stored_frames_v01));
    }
  } else if (frames * per_frame > in.left()) {
    return fail(ErrorCode::truncated, in.where(data_at),
                strfmt("{} frames of {} people x {} points need {} bytes of data, but {} are left", frames,
                       out.people_count, out.point_count, frames * per_frame, in.left()));
  }
  out.frame_count = static_cast<std::uint32_t>(frames);
  const std::size_t samples = static_cast<std::size_t>(frames) * out.people_count * out.point_count;
  out.data.resize(samples * out.dims);
  out.confidence.resize(samples);
  in.f32_array(out.data.data(), out.data.size());
  in.f32_array(out.confidence.data(), out.confidence.size());
  return out;
}

Result<PoseFile> read_pose_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::io, path.string(), "cannot open the file for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end < 0) return fail(ErrorCode::io, path.string(), "cannot find the size of the file");
  in.seekg(0, std::ios::beg);
  std::vector<std::byte> bytes(static_cast<std::size_t>(end));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()))) {
    return fail(ErrorCode::io, path.string(), strfmt("read fewer than {} bytes", bytes.size()));
  }
  return read_pose(bytes, path.string());
}

}  // namespace signcom::import
