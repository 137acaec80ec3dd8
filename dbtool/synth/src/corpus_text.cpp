// BVH and weights CSV text of the corpus (see corpus_text.h).

#include "corpus_text.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

#include "signcom/synth/face_rig.h"

namespace signcom::synth {

void append_compact(std::string& out, double v, int decimals) {
  if (!std::isfinite(v)) v = 0.0;
  std::array<char, 64> buf{};
  auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed, decimals);
  std::size_t n = static_cast<std::size_t>(res.ptr - buf.data());
  if (std::string_view(buf.data(), n).find('.') != std::string_view::npos) {
    while (n > 0 && buf[n - 1] == '0') --n;
    if (n > 0 && buf[n - 1] == '.') --n;
  }
  std::string_view s(buf.data(), n);
  if (s == "-0") s = "0";
  out.append(s);
}

namespace {

// Euler angles (degrees) of q = Rz(z) * Rx(x) * Ry(y), returned as {z, x, y}.
std::array<double, 3> euler_zxy(const glm::quat& q) {
  const glm::mat3 m = glm::mat3_cast(glm::normalize(q));
  // m[c][r]: column c, row r. Row 2 of Rz Rx Ry is (-cx sy, sx, cx cy).
  const double sx = std::clamp(static_cast<double>(m[1][2]), -1.0, 1.0);
  const double x = std::asin(sx);
  const double y = std::atan2(-static_cast<double>(m[0][2]), static_cast<double>(m[2][2]));
  const double z = std::atan2(-static_cast<double>(m[1][0]), static_cast<double>(m[1][1]));
  constexpr double k = 180.0 / std::numbers::pi;
  return {z * k, x * k, y * k};
}

void append_vec(std::string& out, const glm::vec3& v) {
  for (int i = 0; i < 3; ++i) {
    out += ' ';
    append_compact(out, static_cast<double>(v[i]), 4);
  }
}

void write_joint(std::string& out, const Motion& mo, const std::vector<std::vector<std::size_t>>& children,
                 std::size_t j, std::size_t depth) {
  const Skeleton& sk = mo.skeleton;
  const std::string ind(2 * depth, ' ');
  out += ind + (depth == 0 ? "ROOT " : "JOINT ") + sk.names[j] + "\n" + ind + "{\n" + ind + "  OFFSET";
  append_vec(out, sk.offsets[j]);
  out += "\n" + ind + "  CHANNELS ";
  out += mo.animated_translation[j] != 0 ? "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                                         : "3 Zrotation Xrotation Yrotation\n";
  for (std::size_t c : children[j]) write_joint(out, mo, children, c, depth + 1);
  for (const Skeleton::EndSite& e : sk.end_sites) {
    if (e.parent != static_cast<std::int16_t>(j)) continue;
    out += ind + "  End Site\n" + ind + "  {\n" + ind + "    OFFSET";
    append_vec(out, e.offset);
    out += "\n" + ind + "  }\n";
  }
  out += ind + "}\n";
}

}  // namespace

std::string corpus_bvh_text(const Motion& mo) {
  const Skeleton& sk = mo.skeleton;
  const std::size_t nj = sk.joint_count();
  std::vector<std::vector<std::size_t>> children(nj);
  for (std::size_t j = 1; j < nj; ++j) children[static_cast<std::size_t>(sk.parents[j])].push_back(j);
  std::string out = "HIERARCHY\n";
  write_joint(out, mo, children, 0, 0);
  out += "MOTION\nFrames: " + std::to_string(mo.frame_count) + "\nFrame Time: ";
  append_compact(out, mo.frame_time, 6);
  out += '\n';
  out.reserve(out.size() + std::size_t{mo.frame_count} * nj * 20);
  for (std::uint32_t f = 0; f < mo.frame_count; ++f) {
    const auto rot = mo.frame_rotations(f);
    const auto tr = mo.frame_translations(f);
    bool first = true;
    for (std::size_t j = 0; j < nj; ++j) {
      if (mo.animated_translation[j] != 0) {
        for (int i = 0; i < 3; ++i) {
          if (!first) out += ' ';
          first = false;
          append_compact(out, static_cast<double>(tr[j][i]), 3);
        }
      }
      for (double a : euler_zxy(rot[j])) {
        if (!first) out += ' ';
        first = false;
        append_compact(out, a, 3);
      }
    }
    out += '\n';
  }
  return out;
}

std::string corpus_weights_csv(std::span<const float> weights, std::uint32_t frames, double rate) {
  std::string out = "frame,time";
  for (std::string_view n : arkit_blendshape_names()) {
    out += ',';
    out += n;
  }
  out += '\n';
  const std::size_t nb = static_cast<std::size_t>(kArkitBlendshapeCount);
  for (std::uint32_t f = 0; f < frames && std::size_t{f} * nb + nb <= weights.size(); ++f) {
    out += std::to_string(f);
    out += ',';
    append_compact(out, static_cast<double>(f) / rate, 2);
    for (std::size_t i = 0; i < nb; ++i) {
      out += ',';
      append_compact(out, static_cast<double>(weights[std::size_t{f} * nb + i]), 3);
    }
    out += '\n';
  }
  return out;
}

}  // namespace signcom::synth
