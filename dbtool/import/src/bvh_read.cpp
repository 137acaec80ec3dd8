// BVH reader. The hierarchy is read as whitespace-separated tokens (newlines do not matter there);
// the MOTION section is read line by line, one frame per non-blank line. Every failure is an Error
// with "<source>:<line>:<col>"; no input makes it read out of bounds, recurse or allocate more than
// what the text holds.

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "bvh_euler.h"
#include "signcom/import/bvh.h"

namespace signcom::import {
namespace {

// Limits that keep hostile input from costing unbounded memory or time.
constexpr std::size_t kMaxJoints = 32767;                  // parents are int16
constexpr std::size_t kMaxDepth = 256;                     // nested JOINT blocks
constexpr std::size_t kMaxSamples = std::size_t{1} << 26;  // frames x joints kept in memory

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
bool is_space(char c) {
  return is_blank(c) || c == '\n';
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

// A token as it appears in an error message: at most 32 bytes, non-printable bytes as \xNN.
std::string quoted(std::string_view tok) {
  if (tok.empty()) return "end of file";
  std::string s = "'";
  const std::size_t n = std::min<std::size_t>(tok.size(), 32);
  static constexpr char kHex[] = "0123456789abcdef";
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(tok[i]);
    if (c >= 0x20 && c < 0x7f && c != '\'') {
      s += static_cast<char>(c);
    } else {
      s += "\\x";
      s += kHex[c >> 4];
      s += kHex[c & 15];
    }
  }
  if (tok.size() > n) s += "...";
  s += '\'';
  return s;
}

struct Token {
  std::string_view text;  // empty at end of file (or end of line in line mode)
  std::size_t pos = 0;    // byte offset of its first character
};

class Reader {
 public:
  Reader(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  Result<BvhFile> read(const BvhReadOptions& options);

 private:
  // Position of byte `pos` as "source:line:col" (1-based; columns count bytes).
  std::string where(std::size_t pos) const {
    pos = std::min(pos, text_.size());
    std::size_t line = 1, line_start = 0;
    for (std::size_t i = 0; i < pos; ++i)
      if (text_[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    return std::string(source_) + ":" + std::to_string(line) + ":" + std::to_string(pos - line_start + 1);
  }

  std::unexpected<Error> error(ErrorCode code, std::size_t pos, std::string message) const {
    return fail(code, where(pos), std::move(message));
  }
  // "expected X, found 'Y'": a syntax error, or `truncated` when the text ended there.
  std::unexpected<Error> expected(const Token& found, std::string_view what) const {
    return error(found.text.empty() ? ErrorCode::truncated : ErrorCode::syntax, found.pos,
                 "expected " + std::string(what) + ", found " + quoted(found.text));
  }

  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
  }
  void skip_blanks() {
    while (pos_ < text_.size() && is_blank(text_[pos_])) ++pos_;
  }
  // The next token, newlines counting as blanks.
  Token next() {
    skip_space();
    return take_token();
  }
  // The next token on the current line; empty at the end of the line.
  Token next_on_line() {
    skip_blanks();
    return take_token();
  }
  Token take_token() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return {text_.substr(start, pos_ - start), start};
  }

  // Parses `tok` as a finite number that fits a float.
  Result<double> number(const Token& tok, std::string_view what) const {
    std::string_view s = tok.text;
    if (s.empty()) return expected(tok, what);
    if (s.size() > 1 && s[0] == '+' && s[1] != '-') s.remove_prefix(1);
    double v = 0.0;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (res.ec == std::errc::result_out_of_range)
      return error(ErrorCode::bad_value, tok.pos, "expected a finite number, found " + quoted(tok.text));
    if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return expected(tok, what);
    if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max()))
      return error(ErrorCode::bad_value, tok.pos, "expected a finite number, found " + quoted(tok.text));
    return v;
  }

  // Matches `label` ("Frames:", "FrameTime:") letter by letter, ignoring case and blanks between
  // letters, so "Frame Time:", "Frame  Time :" and "Frame\tTime:" all match.
  bool label(std::string_view label) {
    skip_space();
    std::size_t p = pos_;
    for (char want : label) {
      while (p < text_.size() && is_blank(text_[p])) ++p;
      if (p >= text_.size() || std::tolower(static_cast<unsigned char>(text_[p])) !=
                                   std::tolower(static_cast<unsigned char>(want)))
        return false;
      ++p;
    }
    pos_ = p;
    return true;
  }

  Result<glm::vec3> offset_values();
  Result<std::vector<BvhChannel>> channel_list();
  Result<void> hierarchy(BvhFile& file);
  Result<void> motion(BvhFile& file, const BvhReadOptions& options);

  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
};

Result<glm::vec3> Reader::offset_values() {
  glm::vec3 o(0.0f);
  for (int i = 0; i < 3; ++i) {
    const Token t = next();
    auto v = number(t, "an OFFSET value");
    if (!v) return std::unexpected(v.error());
    o[i] = static_cast<float>(*v);
  }
  return o;
}

Result<std::vector<BvhChannel>> Reader::channel_list() {
  const Token count_tok = next();
  unsigned count = 0;
  const auto res =
      std::from_chars(count_tok.text.data(), count_tok.text.data() + count_tok.text.size(), count);
  if (count_tok.text.empty() || res.ec != std::errc() ||
      res.ptr != count_tok.text.data() + count_tok.text.size())
    return expected(count_tok, "a channel count");
  if (count > 6)
    return error(ErrorCode::bad_value, count_tok.pos,
                 "expected a channel count from 0 to 6, found " + quoted(count_tok.text));
  static constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition",
                                                "Xrotation", "Yrotation", "Zrotation"};
  std::vector<BvhChannel> channels;
  for (unsigned i = 0; i < count; ++i) {
    const Token t = next();
    int found = -1;
    for (int k = 0; k < 6; ++k)
      if (iequals(t.text, kNames[k])) found = k;
    if (found < 0) return expected(t, "a channel name (Xposition ... Zrotation)");
    const auto ch = static_cast<BvhChannel>(found);
    if (std::find(channels.begin(), channels.end(), ch) != channels.end())
      return error(ErrorCode::bad_value, t.pos,
                   "expected each channel once per joint, found " + quoted(t.text) + " twice");
    channels.push_back(ch);
  }
  return channels;
}

Result<void> Reader::hierarchy(BvhFile& file) {
  Skeleton& sk = file.motion.skeleton;
  Token t = next();
  if (!iequals(t.text, "HIERARCHY")) return expected(t, "HIERARCHY");
  t = next();
  if (!iequals(t.text, "ROOT")) return expected(t, "ROOT");

  // An open block: the joint it belongs to (or the end site index for End Site blocks).
  struct Open {
    std::size_t joint;
    bool end_site;
    bool has_offset;
    bool has_channels;
  };
  std::vector<Open> stack;

  // Reads "<name> {" after ROOT or JOINT and opens the joint's block.
  auto open_joint = [&](int parent) -> Result<void> {
    const Token name = next();
    if (name.text.empty() || name.text == "{" || name.text == "}") return expected(name, "a joint name");
    if (sk.joint_count() >= kMaxJoints)
      return error(ErrorCode::unsupported, name.pos, "expected at most 32767 joints, found more");
    if (stack.size() >= kMaxDepth)
      return error(ErrorCode::unsupported, name.pos, "expected joints nested at most 256 deep, found deeper");
    if (sk.find(name.text) >= 0)
      return error(ErrorCode::bad_value, name.pos,
                   "expected unique joint names, found " + quoted(name.text) + " a second time");
    const Token brace = next();
    if (brace.text != "{") return expected(brace, "'{' after joint name");
    sk.names.emplace_back(name.text);
    sk.parents.push_back(static_cast<std::int16_t>(parent));
    sk.offsets.emplace_back(0.0f);
    sk.parts.push_back(BodyPart::LowerBody);
    file.channels.emplace_back();
    stack.push_back({sk.joint_count() - 1, false, false, false});
    return {};
  };

  if (auto r = open_joint(kNoParent); !r) return r;
  while (!stack.empty()) {
    t = next();
    Open& top = stack.back();
    if (top.end_site) {
      if (iequals(t.text, "OFFSET") && !top.has_offset) {
        auto o = offset_values();
        if (!o) return std::unexpected(o.error());
        sk.end_sites[top.joint].offset = *o;
        top.has_offset = true;
      } else if (t.text == "}" && top.has_offset) {
        stack.pop_back();
      } else {
        return expected(t, top.has_offset ? "'}' closing End Site" : "OFFSET in End Site");
      }
      continue;
    }
    if (iequals(t.text, "OFFSET") && !top.has_offset) {
      auto o = offset_values();
      if (!o) return std::unexpected(o.error());
      sk.offsets[top.joint] = *o;
      top.has_offset = true;
    } else if (iequals(t.text, "CHANNELS") && !top.has_channels) {
      auto ch = channel_list();
      if (!ch) return std::unexpected(ch.error());
      file.channels[top.joint] = std::move(*ch);
      top.has_channels = true;
    } else if (iequals(t.text, "JOINT") && top.has_offset) {
      if (auto r = open_joint(static_cast<int>(top.joint)); !r) return r;
    } else if (iequals(t.text, "End") && top.has_offset) {
      const Token site = next();
      if (!iequals(site.text, "Site")) return expected(site, "'Site' after 'End'");
      const Token brace = next();
      if (brace.text != "{") return expected(brace, "'{' after End Site");
      if (stack.size() >= kMaxDepth)
        return error(ErrorCode::unsupported, brace.pos,
                     "expected joints nested at most 256 deep, found deeper");
      if (sk.end_sites.size() >= kMaxJoints)
        return error(ErrorCode::unsupported, brace.pos, "expected at most 32767 end sites, found more");
      sk.end_sites.push_back({static_cast<std::int16_t>(top.joint), glm::vec3(0.0f)});
      stack.push_back({sk.end_sites.size() - 1, true, false, false});
    } else if (t.text == "}" && top.has_offset) {
      stack.pop_back();
    } else if (!top.has_offset) {
      return expected(t, "OFFSET");
    } else {
      return expected(t, "JOINT, End Site, CHANNELS or '}'");
    }
  }
  return {};
}

Result<void> Reader::motion(BvhFile& file, const BvhReadOptions& options) {
  Motion& m = file.motion;
  const std::size_t n = m.joint_count();

  Token t = next();
  if (iequals(t.text, "ROOT"))
    return error(ErrorCode::unsupported, t.pos, "expected MOTION after the root joint, found a second ROOT");
  if (!iequals(t.text, "MOTION")) return expected(t, "MOTION");

  if (!label("Frames:")) {
    skip_space();
    return expected(next_on_line(), "'Frames:'");
  }
  Token count_tok = next_on_line();
  std::uint64_t announced = 0;
  {
    const auto res =
        std::from_chars(count_tok.text.data(), count_tok.text.data() + count_tok.text.size(), announced);
    if (count_tok.text.empty() || res.ec == std::errc::invalid_argument ||
        res.ptr != count_tok.text.data() + count_tok.text.size())
      return expected(count_tok, "a frame count");
    if (res.ec == std::errc::result_out_of_range || announced > std::numeric_limits<std::uint32_t>::max())
      return error(ErrorCode::bad_value, count_tok.pos,
                   "expected a frame count below 2^32, found " + quoted(count_tok.text));
  }
  file.frames_announced = static_cast<std::uint32_t>(announced);
  if (const Token extra = next_on_line(); !extra.text.empty()) return expected(extra, "end of line");

  if (!label("FrameTime:")) {
    skip_space();
    return expected(next_on_line(), "'Frame Time:'");
  }
  const Token time_tok = next_on_line();
  auto frame_time = number(time_tok, "a frame time");
  if (!frame_time) return std::unexpected(frame_time.error());
  if (!(*frame_time > 0.0))
    return error(ErrorCode::bad_value, time_tok.pos,
                 "expected a positive frame time, found " + quoted(time_tok.text));
  m.frame_time = *frame_time;
  if (const Token extra = next_on_line(); !extra.text.empty()) return expected(extra, "end of line");

  // Where each channel's value goes: joint and channel.
  std::size_t channel_count = 0;
  for (const auto& ch : file.channels) channel_count += ch.size();
  m.animated_translation.assign(n, 0);
  for (std::size_t j = 0; j < n; ++j)
    for (BvhChannel c : file.channels[j])
      if (c <= BvhChannel::Zposition) m.animated_translation[j] = 1;

  // Reserve by what the text holds, never by what "Frames:" claims.
  std::size_t lines_present = 0;
  {
    bool content = false;
    for (std::size_t i = pos_; i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        lines_present += content ? 1 : 0;
        content = false;
      } else if (!is_blank(text_[i])) {
        content = true;
      }
    }
    lines_present += content ? 1 : 0;
  }
  const std::size_t to_read = channel_count == 0 ? 0 : std::min<std::size_t>(announced, lines_present);
  if (n != 0 && to_read > kMaxSamples / n)
    return error(ErrorCode::unsupported, pos_,
                 "expected at most " + std::to_string(kMaxSamples / n) + " frames for " + std::to_string(n) +
                     " joints, found " + std::to_string(to_read));
  m.rotations.reserve(to_read * n);
  m.translations.reserve(to_read * n);

  std::vector<double> values(channel_count);
  std::uint32_t frames = 0;
  while (frames < to_read) {
    skip_space();
    if (pos_ >= text_.size()) break;
    std::size_t got = 0;
    Token tok;
    for (;;) {
      tok = next_on_line();
      if (tok.text.empty()) break;
      if (got == channel_count)
        return error(ErrorCode::syntax, tok.pos,
                     "expected " + std::to_string(channel_count) + " values on frame line " +
                         std::to_string(frames + 1) + ", found more: " + quoted(tok.text));
      auto v = number(tok, "a channel value");
      if (!v) return std::unexpected(v.error());
      values[got++] = *v;
    }
    if (got < channel_count) {
      // A short last line without its newline is where a cut file ends: drop it.
      if (pos_ >= text_.size() && options.allow_truncated) break;
      return error(pos_ >= text_.size() ? ErrorCode::truncated : ErrorCode::syntax, tok.pos,
                   "expected " + std::to_string(channel_count) + " values on frame line " +
                       std::to_string(frames + 1) + ", found " + std::to_string(got));
    }
    std::size_t k = 0;
    for (std::size_t j = 0; j < n; ++j) {
      glm::dquat q(1.0, 0.0, 0.0, 0.0);
      glm::vec3 tr = m.skeleton.offsets[j];
      for (BvhChannel c : file.channels[j]) {
        const double v = values[k++];
        switch (c) {
          case BvhChannel::Xposition:
            tr.x = static_cast<float>(v);
            break;
          case BvhChannel::Yposition:
            tr.y = static_cast<float>(v);
            break;
          case BvhChannel::Zposition:
            tr.z = static_cast<float>(v);
            break;
          case BvhChannel::Xrotation:
            q = q * detail::axis_rotation(0, v);
            break;
          case BvhChannel::Yrotation:
            q = q * detail::axis_rotation(1, v);
            break;
          case BvhChannel::Zrotation:
            q = q * detail::axis_rotation(2, v);
            break;
        }
      }
      m.rotations.push_back(glm::quat(glm::normalize(q)));
      m.translations.push_back(tr);
    }
    ++frames;
  }
  m.frame_count = frames;

  if (frames < announced) {
    if (!options.allow_truncated)
      return error(ErrorCode::truncated, text_.size(),
                   "expected " + std::to_string(announced) + " frame lines, found " + std::to_string(frames));
    file.truncated = true;
  } else {
    skip_space();
    if (pos_ < text_.size())
      return expected(take_token(), "end of file after " + std::to_string(frames) + " frames");
  }
  return {};
}

Result<BvhFile> Reader::read(const BvhReadOptions& options) {
  BvhFile file;
  if (auto r = hierarchy(file); !r) return std::unexpected(r.error());
  if (auto r = motion(file, options); !r) return std::unexpected(r.error());
  return file;
}

}  // namespace

Result<BvhFile> read_bvh(std::string_view text, std::string_view source, BvhReadOptions options) {
  return Reader(text, source).read(options);
}

Result<BvhFile> read_bvh_file(const std::filesystem::path& path, BvhReadOptions options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::io, path.string(), "cannot open the file for reading");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) return fail(ErrorCode::io, path.string(), "read failed");
  const std::string text = std::move(buf).str();
  return read_bvh(text, path.string(), options);
}

}  // namespace signcom::import
