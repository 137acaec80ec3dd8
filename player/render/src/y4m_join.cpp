// y4m_side_by_side (image.h): two YUV4MPEG2 streams joined left and right, one frame in memory per
// stream.

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "signcom/core/strfmt.h"
#include "signcom/render/image.h"

namespace signcom::render {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

struct Stream {
  File file;
  std::string path;
  int width = 0;
  int height = 0;
  std::string rate;    // the F token, "25:1"
  std::string chroma;  // the C token ("420jpeg" when absent)
  std::uint64_t offset = 0;
  std::vector<std::uint8_t> frame;  // Y then Cb then Cr of the last frame read
  bool ended = false;

  std::size_t frame_bytes() const {
    const std::size_t luma = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    return luma + 2 * (luma / 4);
  }
};

// Reads one '\n'-terminated line of at most 1024 bytes.
Result<std::string> read_line(Stream& s, const char* what) {
  std::string line;
  for (;;) {
    const int c = std::fgetc(s.file.get());
    if (c == EOF) {
      return fail(ErrorCode::syntax, strfmt("{}:{}", s.path, s.offset),
                  strfmt("the stream ends inside the {}", what));
    }
    ++s.offset;
    if (c == '\n') return line;
    line.push_back(static_cast<char>(c));
    if (line.size() > 1024) {
      return fail(ErrorCode::syntax, strfmt("{}:{}", s.path, s.offset),
                  strfmt("the {} is longer than 1024 bytes", what));
    }
  }
}

Result<Stream> open_stream(const std::filesystem::path& path) {
  Stream s;
  s.path = path.string();
  s.file.reset(std::fopen(path.c_str(), "rb"));
  if (!s.file) return fail(ErrorCode::io, s.path, "cannot open for reading");
  auto header = read_line(s, "stream header");
  if (!header) return std::unexpected(header.error());
  if (!header->starts_with("YUV4MPEG2 ")) {
    return fail(ErrorCode::syntax, s.path + ":0", "expected the signature 'YUV4MPEG2 '");
  }
  s.chroma = "420jpeg";
  std::size_t at = 10;
  while (at < header->size()) {
    std::size_t end = header->find(' ', at);
    if (end == std::string::npos) end = header->size();
    const std::string token = header->substr(at, end - at);
    if (!token.empty()) {
      const char tag = token[0];
      const std::string value = token.substr(1);
      if (tag == 'W' || tag == 'H') {
        int v = 0;
        for (char c : value) v = c >= '0' && c <= '9' && v < 100000 ? v * 10 + (c - '0') : -1;
        if (v <= 0)
          return fail(ErrorCode::syntax, strfmt("{}:{}", s.path, at), strfmt("bad size token '{}'", token));
        (tag == 'W' ? s.width : s.height) = v;
      } else if (tag == 'F') {
        s.rate = value;
      } else if (tag == 'C') {
        s.chroma = value;
      }
    }
    at = end + 1;
  }
  if (s.width == 0 || s.height == 0)
    return fail(ErrorCode::syntax, s.path + ":0", "the header has no W or H");
  if (!s.chroma.starts_with("420")) {
    return fail(ErrorCode::mismatch, s.path, strfmt("chroma '{}' (only 4:2:0 streams are joined)", s.chroma));
  }
  if (s.width % 2 != 0 || s.height % 2 != 0)
    return fail(ErrorCode::mismatch, s.path, "odd size in a 4:2:0 stream");
  s.frame.assign(s.frame_bytes(), 0);
  return s;
}

// The next frame into s.frame; at the end of the stream s.ended is set and s.frame kept.
Result<void> next_frame(Stream& s) {
  if (s.ended) return {};
  const int c = std::fgetc(s.file.get());
  if (c == EOF) {
    s.ended = true;
    return {};
  }
  std::ungetc(c, s.file.get());
  const std::uint64_t at = s.offset;
  auto line = read_line(s, "frame header");
  if (!line) return std::unexpected(line.error());
  if (!line->starts_with("FRAME")) {
    return fail(ErrorCode::syntax, strfmt("{}:{}", s.path, at), "expected 'FRAME'");
  }
  if (std::fread(s.frame.data(), 1, s.frame.size(), s.file.get()) != s.frame.size()) {
    return fail(ErrorCode::syntax, strfmt("{}:{}", s.path, s.offset), "the stream ends inside a frame");
  }
  s.offset += s.frame.size();
  return {};
}

}  // namespace

Result<std::uint64_t> y4m_side_by_side(const std::filesystem::path& left, const std::filesystem::path& right,
                                       const std::filesystem::path& out) {
  auto l = open_stream(left);
  if (!l) return std::unexpected(l.error());
  auto r = open_stream(right);
  if (!r) return std::unexpected(r.error());
  if (l->height != r->height || l->rate != r->rate) {
    return fail(ErrorCode::mismatch, out.string(),
                strfmt("{} is {} high at {}, {} is {} high at {}: expected the same height and rate", l->path,
                       l->height, l->rate, r->path, r->height, r->rate));
  }
  const int w = l->width + r->width;
  const int h = l->height;
  File o(std::fopen(out.c_str(), "wb"));
  if (!o) return fail(ErrorCode::io, out.string(), "cannot open for writing");
  const std::string header = strfmt("YUV4MPEG2 W{} H{} F{} Ip A1:1 C420jpeg\n", w, h, l->rate);
  if (std::fwrite(header.data(), 1, header.size(), o.get()) != header.size()) {
    return fail(ErrorCode::io, out.string(), "write of the stream header failed");
  }
  std::vector<std::uint8_t> joined(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3 / 2);
  std::uint64_t frames = 0;
  for (;;) {
    if (auto e = next_frame(*l); !e) return std::unexpected(e.error());
    if (auto e = next_frame(*r); !e) return std::unexpected(e.error());
    if (l->ended && r->ended) break;
    if (frames == 0 && (l->ended || r->ended)) {
      return fail(ErrorCode::bad_value, (l->ended ? *l : *r).path, "the stream has no frame");
    }
    // Each plane, row by row: the left row then the right row.
    std::size_t dst = 0;
    std::size_t lsrc = 0;
    std::size_t rsrc = 0;
    for (int plane = 0; plane < 3; ++plane) {
      const int div = plane == 0 ? 1 : 2;
      const std::size_t lw = static_cast<std::size_t>(l->width / div);
      const std::size_t rw = static_cast<std::size_t>(r->width / div);
      for (int y = 0; y < h / div; ++y) {
        std::memcpy(&joined[dst], &l->frame[lsrc], lw);
        std::memcpy(&joined[dst + lw], &r->frame[rsrc], rw);
        dst += lw + rw;
        lsrc += lw;
        rsrc += rw;
      }
    }
    static constexpr char kFrame[] = "FRAME\n";
    if (std::fwrite(kFrame, 1, 6, o.get()) != 6 ||
        std::fwrite(joined.data(), 1, joined.size(), o.get()) != joined.size()) {
      return fail(ErrorCode::io, out.string(), strfmt("write of frame {} failed", frames));
    }
    ++frames;
  }
  if (std::fclose(o.release()) != 0) return fail(ErrorCode::io, out.string(), "close failed");
  return frames;
}

}  // namespace signcom::render
