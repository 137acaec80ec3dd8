// BVH writer: every joint gets "Zrotation Xrotation Yrotation", joints with animated translation
// get "Xposition Yposition Zposition" first. Joints are written depth first, children in index
// order, so a skeleton stored in depth-first order (as read_bvh gives it) reads back unchanged.

#include <array>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "bvh_euler.h"
#include "signcom/import/bvh.h"

namespace signcom::import {
namespace {

// Appends `v` in fixed notation with `decimals` digits after the point ("-0.000000" becomes
// "0.000000" so that files do not carry negative zeros).
void append_fixed(std::string& out, double v, int decimals) {
  assert(std::isfinite(v) && "write_bvh: motion values must be finite");
  if (!std::isfinite(v)) v = 0.0;
  std::array<char, 512> buf{};
  auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed, decimals);
  std::string_view s(buf.data(), static_cast<std::size_t>(res.ptr - buf.data()));
  if (s.starts_with('-') && s.find_first_not_of("-0.") == std::string_view::npos) s.remove_prefix(1);
  out.append(s);
}

// The shortest fixed notation, at least 6 decimals, that reads back as exactly `v`.
std::string frame_time_text(double v) {
  std::string s;
  for (int decimals = 6; decimals <= 20; ++decimals) {
    s.clear();
    append_fixed(s, v, decimals);
    double back = 0.0;
    std::from_chars(s.data(), s.data() + s.size(), back);
    if (back == v) break;
  }
  return s;
}

// BVH names are single tokens: blanks and braces become '_', an empty name becomes "joint<i>".
std::string token_name(const std::string& name, std::size_t index, std::string_view fallback) {
  if (name.empty()) return std::string(fallback) + std::to_string(index);
  std::string s = name;
  for (char& c : s)
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '{' || c == '}') c = '_';
  return s;
}

// Appends a float stored in the motion (offset, translation) in the shortest fixed notation that
// reads back as the same float, so "20.6881" stays "20.6881".
void append_float(std::string& out, float v) {
  assert(std::isfinite(v) && "write_bvh: motion values must be finite");
  if (!std::isfinite(v) || v == 0.0f) v = 0.0f;
  std::array<char, 128> buf{};
  auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed);
  out.append(buf.data(), static_cast<std::size_t>(res.ptr - buf.data()));
}

void indent(std::string& out, std::size_t depth) {
  out.append(2 * depth, ' ');
}

void append_offset(std::string& out, std::size_t depth, const glm::vec3& o) {
  indent(out, depth);
  out += "OFFSET ";
  append_float(out, o.x);
  out += ' ';
  append_float(out, o.y);
  out += ' ';
  append_float(out, o.z);
  out += '\n';
}

struct HierarchyWriter {
  const Motion& motion;
  std::vector<std::vector<std::size_t>> children;
  std::vector<std::vector<std::size_t>> sites;
  std::vector<std::size_t> order;  // joints in the order they are written

  void joint(std::string& out, std::size_t j, std::size_t depth) {
    const Skeleton& sk = motion.skeleton;
    order.push_back(j);
    indent(out, depth);
    out += depth == 0 ? "ROOT " : "JOINT ";
    out += token_name(sk.names[j], j, "joint");
    out += '\n';
    indent(out, depth);
    out += "{\n";
    append_offset(out, depth + 1, sk.offsets[j]);
    indent(out, depth + 1);
    if (motion.animated_translation[j] != 0)
      out += "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    else
      out += "CHANNELS 3 Zrotation Xrotation Yrotation\n";
    for (std::size_t c : children[j]) joint(out, c, depth + 1);
    for (std::size_t e : sites[j]) {
      indent(out, depth + 1);
      out += "End Site\n";
      indent(out, depth + 1);
      out += "{\n";
      append_offset(out, depth + 2, sk.end_sites[e].offset);
      indent(out, depth + 1);
      out += "}\n";
    }
    indent(out, depth);
    out += "}\n";
  }
};

}  // namespace

void write_bvh(const Motion& motion, std::ostream& out) {
  const Skeleton& sk = motion.skeleton;
  const std::size_t n = sk.joint_count();
  assert(sk.is_valid());
  assert(motion.rotations.size() == std::size_t{motion.frame_count} * n);
  assert(motion.translations.size() == std::size_t{motion.frame_count} * n);
  assert(motion.animated_translation.size() == n);

  HierarchyWriter w{
      motion, std::vector<std::vector<std::size_t>>(n), std::vector<std::vector<std::size_t>>(n), {}};
  std::vector<std::size_t> roots;
  for (std::size_t j = 0; j < n; ++j) {
    const int p = sk.parents[j];
    if (p < 0 || static_cast<std::size_t>(p) >= n)
      roots.push_back(j);
    else
      w.children[static_cast<std::size_t>(p)].push_back(j);
  }
  for (std::size_t e = 0; e < sk.end_sites.size(); ++e) {
    const int p = sk.end_sites[e].parent;
    if (p >= 0 && static_cast<std::size_t>(p) < n) w.sites[static_cast<std::size_t>(p)].push_back(e);
  }

  std::string text = "HIERARCHY\n";
  for (std::size_t r : roots) w.joint(text, r, 0);
  text += "MOTION\nFrames: ";
  text += std::to_string(motion.frame_count);
  text += "\nFrame Time: ";
  text += frame_time_text(motion.frame_time);
  text += '\n';
  out << text;

  std::string line;
  for (std::uint32_t f = 0; f < motion.frame_count; ++f) {
    line.clear();
    const auto rot = motion.frame_rotations(f);
    const auto tr = motion.frame_translations(f);
    bool first = true;
    auto value = [&](double v) {
      if (!first) line += ' ';
      first = false;
      append_fixed(line, v, 6);
    };
    auto position = [&](float v) {
      if (!first) line += ' ';
      first = false;
      append_float(line, v);
    };
    for (std::size_t j : w.order) {
      if (motion.animated_translation[j] != 0) {
        position(tr[j].x);
        position(tr[j].y);
        position(tr[j].z);
      }
      const auto e = detail::quat_to_euler_zxy(rot[j]);
      value(e[0]);
      value(e[1]);
      value(e[2]);
    }
    line += '\n';
    out << line;
  }
}

}  // namespace signcom::import
