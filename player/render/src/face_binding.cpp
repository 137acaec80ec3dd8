#include "signcom/render/face_binding.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <optional>
#include <string_view>

#include "signcom/core/strfmt.h"

namespace signcom::render {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A target's name without what precedes its last '.' ("h_expressions.Kiss_h" -> "Kiss_h").
std::string_view leaf(std::string_view name) {
  const auto p = name.rfind('.');
  return p == std::string_view::npos ? name : name.substr(p + 1);
}

// One rule of a table: output = gain * op(a, b), names of ARKit inputs and of avatar outputs.
struct TableRule {
  FaceBinding::Op op;
  std::string_view a;
  std::string_view b;
  float gain;
  std::array<std::string_view, 2> outputs;
};

using Op = FaceBinding::Op;

// ARKit -> Rocketbox `h_expressions.<output>` (L and R are the face's own left and right, as
// ARKit's Left and Right are).
constexpr std::array<TableRule, 34> kRocketbox{{
    {Op::copy, "eyeBlinkLeft", "", 1.0f, {"LeyeClose_h", ""}},
    {Op::copy, "eyeBlinkRight", "", 1.0f, {"ReyeClose_h", ""}},
    {Op::copy, "eyeSquintLeft", "", 1.0f, {"Lsquint_h", ""}},
    {Op::copy, "eyeSquintRight", "", 1.0f, {"Rsquint_h", ""}},
    {Op::copy, "eyeWideLeft", "", 1.0f, {"LeyeOpen_h", ""}},
    {Op::copy, "eyeWideRight", "", 1.0f, {"ReyeOpen_h", ""}},
    {Op::copy, "browDownLeft", "", 1.0f, {"LbrowDown_h", "LLbrowDown_h"}},
    {Op::copy, "browDownRight", "", 1.0f, {"RbrowDown_h", "RRbrowDown_h"}},
    {Op::copy, "browInnerUp", "", 1.0f, {"LbrowUp_h", "RbrowUp_h"}},
    {Op::copy, "browOuterUpLeft", "", 1.0f, {"LLbrowUp_h", ""}},
    {Op::copy, "browOuterUpRight", "", 1.0f, {"RRbrowUp_h", ""}},
    {Op::a_not_b, "jawOpen", "mouthFunnel", 1.0f, {"MouthOpen_h", ""}},
    {Op::min, "jawOpen", "mouthFunnel", 1.0f, {"AO_a_h", ""}},
    {Op::a_not_b, "mouthFunnel", "jawOpen", 1.0f, {"UW_U_h", ""}},
    {Op::copy, "mouthPucker", "", 1.0f, {"Kiss_h", ""}},
    {Op::copy, "jawForward", "", 1.0f, {"JawFront_h", ""}},
    {Op::copy, "jawLeft", "", 1.0f, {"Ljaw_h", ""}},
    {Op::copy, "jawRight", "", 1.0f, {"Rjaw_h", ""}},
    {Op::copy, "mouthSmileLeft", "", 1.0f, {"LsmileClose_h", ""}},
    {Op::copy, "mouthSmileRight", "", 1.0f, {"RsmileClose_h", ""}},
    {Op::copy, "mouthFrownLeft", "", 1.0f, {"LmouthSad_h", ""}},
    {Op::copy, "mouthFrownRight", "", 1.0f, {"RmouthSad_h", ""}},
    {Op::copy, "mouthUpperUpLeft", "", 1.0f, {"LlipUp_h", ""}},
    {Op::copy, "mouthUpperUpRight", "", 1.0f, {"RlipUp_h", ""}},
    {Op::copy, "mouthLowerDownLeft", "", 1.0f, {"LlipDown_h", ""}},
    {Op::copy, "mouthLowerDownRight", "", 1.0f, {"RlipDown_h", ""}},
    {Op::copy, "mouthLeft", "", 1.0f, {"LlipSide_h", ""}},
    {Op::copy, "mouthRight", "", 1.0f, {"RlipSide_h", ""}},
    {Op::copy, "mouthStretchLeft", "", 1.0f, {"LlipCorner_h", ""}},
    {Op::copy, "mouthStretchRight", "", 1.0f, {"RlipCorner_h", ""}},
    {Op::copy, "mouthRollUpper", "", 1.0f, {"MPB_Up_h", ""}},
    {Op::copy, "mouthRollLower", "", 1.0f, {"MPB_Down_h", ""}},
    {Op::copy, "cheekPuff", "", 1.0f, {"Lblow_h", "Rblow_h"}},
    {Op::mean, "noseSneerLeft", "noseSneerRight", 1.0f, {"Ldisgust_h", "Rdisgust_h"}},
}};

// ARKit -> VRM 1.0 expression presets.
constexpr std::array<TableRule, 12> kVrm{{
    {Op::a_not_b, "jawOpen", "mouthFunnel", 1.0f, {"aa", ""}},
    {Op::min, "jawOpen", "mouthFunnel", 1.0f, {"oh", ""}},
    {Op::a_not_b, "mouthFunnel", "jawOpen", 1.0f, {"ou", ""}},
    {Op::copy, "mouthPucker", "", 1.0f, {"ou", ""}},
    {Op::mean, "mouthStretchLeft", "mouthStretchRight", 1.0f, {"ee", ""}},
    {Op::mean, "mouthSmileLeft", "mouthSmileRight", 0.5f, {"ih", ""}},
    {Op::mean, "mouthSmileLeft", "mouthSmileRight", 1.0f, {"happy", ""}},
    {Op::mean, "mouthFrownLeft", "mouthFrownRight", 1.0f, {"sad", ""}},
    {Op::mean, "browDownLeft", "browDownRight", 1.0f, {"angry", ""}},
    {Op::copy, "browInnerUp", "", 1.0f, {"surprised", ""}},
    // Blinks: both eyes together through `blink`, the difference through one eye's expression
    // (when the avatar has no one-eyed blinks, `blink` takes the mean: see create()).
    {Op::min, "eyeBlinkLeft", "eyeBlinkRight", 1.0f, {"blink", ""}},
    {Op::excess, "eyeBlinkLeft", "eyeBlinkRight", 1.0f, {"blinkLeft", ""}},
}};

// Expression names a plain glTF's morph targets may carry (RobotExpressive: Angry, Surprised,
// Sad), with the VRM 1.0 preset each stands for.
constexpr std::array<std::pair<std::string_view, std::string_view>, 18> kTargetExpressions{{
    {"aa", "aa"},
    {"a", "aa"},
    {"ih", "ih"},
    {"i", "ih"},
    {"ou", "ou"},
    {"u", "ou"},
    {"ee", "ee"},
    {"e", "ee"},
    {"oh", "oh"},
    {"o", "oh"},
    {"blink", "blink"},
    {"happy", "happy"},
    {"joy", "happy"},
    {"smile", "happy"},
    {"angry", "angry"},
    {"sad", "sad"},
    {"sorrow", "sad"},
    {"surprised", "surprised"},
}};

float evaluate(Op op, float a, float b) {
  switch (op) {
    case Op::copy:
      return a;
    case Op::min:
      return std::min(a, b);
    case Op::a_not_b:
      return a * (1.0f - std::clamp(b, 0.0f, 1.0f));
    case Op::excess:
      return std::max(0.0f, a - b);
    case Op::mean:
      return 0.5f * (a + b);
  }
  return 0.0f;
}

const char* op_text(Op op) {
  switch (op) {
    case Op::copy:
      return "{}";
    case Op::min:
      return "min({}, {})";
    case Op::a_not_b:
      return "{} * (1 - {})";
    case Op::excess:
      return "max(0, {} - {})";
    case Op::mean:
      return "mean({}, {})";
  }
  return "?";
}

}  // namespace

std::string_view scheme_name(FaceBinding::Scheme s) {
  switch (s) {
    case FaceBinding::Scheme::none:
      return "none";
    case FaceBinding::Scheme::arkit:
      return "ARKit names";
    case FaceBinding::Scheme::rocketbox:
      return "Rocketbox h_expressions";
    case FaceBinding::Scheme::vrm:
      return "VRM expressions";
  }
  return "?";
}

FaceBinding FaceBinding::create(const Avatar& avatar, std::span<const std::string> names) {
  FaceBinding b;
  auto input = [&](std::string_view n) -> std::optional<std::uint32_t> {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return static_cast<std::uint32_t>(i);
    return std::nullopt;
  };
  // Every target of the avatar by its lower-case leaf name.
  auto targets_named = [&](std::string_view want) {
    std::vector<Target> out;
    const std::string w = lower(want);
    for (std::size_t m = 0; m < avatar.meshes.size(); ++m) {
      const auto& tn = avatar.meshes[m].target_names;
      for (std::size_t t = 0; t < tn.size(); ++t)
        if (lower(leaf(tn[t])) == w)
          out.push_back({static_cast<std::uint32_t>(m), static_cast<std::uint32_t>(t)});
    }
    return out;
  };
  std::vector<std::uint8_t> used(names.size(), 0);
  auto add_rule = [&](Op op, std::uint32_t a, std::uint32_t c, float gain, const std::vector<Out>& outs) {
    if (outs.empty()) return;
    b.rules_.push_back({op, a, c, gain, static_cast<std::uint32_t>(b.outs_.size()),
                        static_cast<std::uint32_t>(outs.size())});
    b.outs_.insert(b.outs_.end(), outs.begin(), outs.end());
    used[a] = 1;
    if (op != Op::copy) used[c] = 1;
  };

  // 1. ARKit names, one to one.
  std::size_t direct = 0;
  for (std::size_t i = 0; i < names.size(); ++i) direct += targets_named(names[i]).empty() ? 0 : 1;
  if (direct > 0 && direct * 4 >= names.size()) {
    b.scheme_ = Scheme::arkit;
    for (std::size_t i = 0; i < names.size(); ++i) {
      std::vector<Out> outs;
      for (const Target& t : targets_named(names[i])) outs.push_back({t, 1.0f});
      add_rule(Op::copy, static_cast<std::uint32_t>(i), 0, 1.0f, outs);
    }
  }
  // 2. Rocketbox heads.
  if (b.scheme_ == Scheme::none) {
    std::size_t found = 0;
    for (const TableRule& r : kRocketbox)
      for (std::string_view o : r.outputs) found += !o.empty() && !targets_named(o).empty() ? 1 : 0;
    if (found > 0) {
      b.scheme_ = Scheme::rocketbox;
      for (const TableRule& r : kRocketbox) {
        const auto a = input(r.a);
        const auto c = r.b.empty() ? a : input(r.b);
        if (!a || !c) continue;
        std::vector<Out> outs;
        for (std::string_view o : r.outputs) {
          if (o.empty()) continue;
          for (const Target& t : targets_named(o)) outs.push_back({t, 1.0f});
          for (const Target& t : targets_named(std::string("t_") + std::string(o))) outs.push_back({t, 1.0f});
        }
        add_rule(r.op, *a, *c, r.gain, outs);
      }
    }
  }
  // 3. Expressions: the file's (VRM) or morph targets named as expressions.
  if (b.scheme_ == Scheme::none) {
    std::vector<Expression> expressions = avatar.expressions;
    if (expressions.empty()) {
      for (std::size_t m = 0; m < avatar.meshes.size(); ++m) {
        const auto& tn = avatar.meshes[m].target_names;
        for (std::size_t t = 0; t < tn.size(); ++t) {
          for (const auto& [name, preset] : kTargetExpressions) {
            if (lower(leaf(tn[t])) != name) continue;
            expressions.push_back({std::string(preset), {{static_cast<int>(m), static_cast<int>(t), 1.0f}}});
          }
        }
      }
    }
    auto binds_of = [&](std::string_view preset) {
      std::vector<Out> outs;
      const std::string want = lower(preset);
      for (const Expression& e : expressions) {
        if (lower(e.name) != want) continue;
        for (const ExpressionBind& eb : e.binds)
          outs.push_back(
              {{static_cast<std::uint32_t>(eb.mesh), static_cast<std::uint32_t>(eb.target)}, eb.weight});
      }
      return outs;
    };
    const bool one_eyed = !binds_of("blinkLeft").empty() && !binds_of("blinkRight").empty();
    for (const TableRule& r : kVrm) {
      const auto a = input(r.a);
      const auto c = r.b.empty() ? a : input(r.b);
      if (!a || !c) continue;
      const std::vector<Out> outs = binds_of(r.outputs[0]);
      if (outs.empty()) continue;
      b.scheme_ = Scheme::vrm;
      if (r.outputs[0] == "blink" && !one_eyed) {
        add_rule(Op::mean, *a, *c, r.gain, outs);
      } else if (r.outputs[0] == "blinkLeft") {
        add_rule(Op::excess, *a, *c, r.gain, outs);
        add_rule(Op::excess, *c, *a, r.gain, binds_of("blinkRight"));
      } else {
        add_rule(r.op, *a, *c, r.gain, outs);
      }
    }
  }
  for (const Out& o : b.outs_) {
    const bool seen = std::any_of(b.driven_.begin(), b.driven_.end(), [&](const Target& t) {
      return t.mesh == o.target.mesh && t.target == o.target.target;
    });
    if (!seen) b.driven_.push_back(o.target);
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    if (used[i] == 0) b.missing_.push_back(names[i]);
  return b;
}

void FaceBinding::apply(std::span<const float> weights, AvatarPose& pose) const {
  for (const Target& t : driven_) pose.weights[t.mesh][t.target] = 0.0f;
  for (const Rule& r : rules_) {
    if (r.a >= weights.size() || r.b >= weights.size()) continue;
    const float v = r.gain * evaluate(r.op, weights[r.a], weights[r.b]);
    for (std::uint32_t k = 0; k < r.out_count; ++k) {
      const Out& o = outs_[r.first_out + k];
      pose.weights[o.target.mesh][o.target.target] += v * o.weight;
    }
  }
  if (scheme_ == Scheme::arkit) return;  // one to one: the face model's range is kept as it is
  for (const Target& t : driven_) {
    float& w = pose.weights[t.mesh][t.target];
    w = std::clamp(w, 0.0f, 1.0f);
  }
}

std::vector<std::string> FaceBinding::describe(const Avatar& avatar,
                                               std::span<const std::string> names) const {
  std::vector<std::string> lines;
  for (const Rule& r : rules_) {
    std::string in =
        r.op == Op::copy ? strfmt(op_text(r.op), names[r.a]) : strfmt(op_text(r.op), names[r.a], names[r.b]);
    if (r.gain != 1.0f) in = strfmt("{} * {}", r.gain, in);
    std::string out;
    for (std::uint32_t k = 0; k < r.out_count; ++k) {
      const Out& o = outs_[r.first_out + k];
      const Mesh& m = avatar.meshes[o.target.mesh];
      out += (k == 0 ? "" : ", ") + m.target_names[o.target.target];
      if (o.weight != 1.0f) out += strfmt(" x{}", o.weight);
    }
    lines.push_back(in + " -> " + out);
  }
  return lines;
}

}  // namespace signcom::render
