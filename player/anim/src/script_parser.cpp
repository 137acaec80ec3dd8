// The scenario script parser: recursive descent over script_lexer tokens into a Timeline.

#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "quat_math.h"
#include "script_lexer.h"
#include "signcom/anim/script.h"

namespace signcom::anim {
namespace {

using script::Tok;
using script::Token;

constexpr std::size_t kMaxDepth = 16;

class Parser {
 public:
  Parser(std::string_view text, const Skeleton& skeleton, const ScriptOptions& options)
      : tokens_(script::lex(text)),
        skeleton_(skeleton),
        options_(options),
        timeline_(skeleton, options.timeline) {}

  Result<Timeline> run() {
    if (auto r = block(Timeline::kRoot, 0); !r) return std::unexpected(r.error());
    if (peek().kind != Tok::end) return expected("a statement ('at', 'after', 'blender')");
    return std::move(timeline_);
  }

 private:
  using Status = Result<void>;

  const Token& peek() const { return tokens_[pos_]; }
  const Token& next() { return tokens_[pos_ < tokens_.size() - 1 ? pos_++ : pos_]; }
  bool accept(Tok k) {
    if (peek().kind != k) return false;
    next();
    return true;
  }
  bool accept_word(std::string_view w) {
    if (peek().kind != Tok::word || peek().text != w) return false;
    next();
    return true;
  }
  std::string where(const Token& t) const {
    return options_.name + ":" + std::to_string(t.line) + ":" + std::to_string(t.column);
  }
  std::unexpected<Error> error_at(const Token& t, ErrorCode code, const std::string& msg) const {
    return fail(code, where(t), msg);
  }
  std::unexpected<Error> expected(const std::string& what) const {
    return error_at(peek(), ErrorCode::syntax,
                    "found '" + std::string(script::describe(peek())) + "', expected " + what);
  }
  void skip_newlines() {
    while (accept(Tok::newline)) {
    }
  }
  Status end_of_line() {
    if (peek().kind == Tok::end || accept(Tok::newline)) return {};
    return expected("end of line");
  }

  Result<double> number(const char* what) {
    const Token& t = peek();
    if (t.kind != Tok::word) return expected(what);
    std::string_view s = t.text;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    double v = 0.0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || s.empty() || !std::isfinite(v))
      return expected(what);
    next();
    return v;
  }
  Result<std::uint64_t> integer(const char* what) {
    const Token& t = peek();
    std::uint64_t v = 0;
    if (t.kind != Tok::word) return expected(what);
    const auto [p, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
    if (ec != std::errc() || p != t.text.data() + t.text.size()) return expected(what);
    next();
    return v;
  }
  Result<glm::vec3> vec3() {
    if (!accept(Tok::lparen)) return expected("'(' opening a vector (x,y,z)");
    glm::vec3 v(0.0f);
    for (int i = 0; i < 3; ++i) {
      if (i > 0 && !accept(Tok::comma)) return expected("',' between vector components");
      auto c = number("a number");
      if (!c) return std::unexpected(c.error());
      if (std::abs(*c) > 1e6)
        return error_at(tokens_[pos_ - 1], ErrorCode::bad_value, "vector component beyond 1e6");
      v[i] = static_cast<float>(*c);
    }
    if (!accept(Tok::rparen)) return expected("')' closing the vector");
    return v;
  }
  Result<PartMask> parts() {
    PartMask mask = 0;
    do {
      const Token& t = peek();
      if (t.kind != Tok::word) return expected("a body part (UpperBody, Spine, Head, RightUpper, ...)");
      const auto m = parse_part_mask(t.text);
      if (!m) return error_at(t, ErrorCode::not_found, "unknown body part '" + std::string(t.text) + "'");
      mask |= *m;
      next();
    } while (accept(Tok::comma));
    return mask;
  }
  Result<std::uint16_t> joint() {
    const Token& t = peek();
    if (t.kind != Tok::word) return expected("a joint name");
    const int j = skeleton_.find(t.text);
    if (j < 0)
      return error_at(t, ErrorCode::not_found,
                      "no joint named '" + std::string(t.text) + "' in the skeleton");
    next();
    return static_cast<std::uint16_t>(j);
  }
  // GLOSS or GLOSS#k.
  Result<MotionRef> motion_ref() {
    const Token& t = peek();
    if (t.kind != Tok::word) return expected("a gloss (GLOSS or GLOSS#k)");
    const Token gloss = next();
    std::uint64_t k = 0;
    if (accept(Tok::hash)) {
      auto n = integer("an instance number after '#'");
      if (!n) return std::unexpected(n.error());
      k = *n;
    }
    if (!options_.lookup)
      return error_at(gloss, ErrorCode::not_found,
                      "no gloss lookup given to resolve '" + std::string(gloss.text) + "'");
    std::optional<MotionRef> m;
    if (k <= 0xffffffffu) m = options_.lookup(gloss.text, static_cast<std::uint32_t>(k));
    if (!m)
      return error_at(gloss, ErrorCode::not_found,
                      "gloss '" + std::string(gloss.text) + "' has no instance " + std::to_string(k));
    return *m;
  }
  Result<std::pair<double, double>> pair() {
    auto a = number("a number");
    if (!a) return std::unexpected(a.error());
    double b = *a;
    if (accept(Tok::comma)) {
      auto bb = number("a number after ','");
      if (!bb) return std::unexpected(bb.error());
      b = *bb;
    }
    return std::pair{*a, b};
  }

  Status block(BlenderId parent, std::size_t depth) {
    for (;;) {
      skip_newlines();
      const Token& t = peek();
      if (t.kind == Tok::end || t.kind == Tok::rbrace) return {};
      if (t.kind != Tok::word) return expected("a statement ('at', 'after', 'blender')");
      if (t.text == "blender") {
        if (auto r = blender(parent, depth); !r) return r;
      } else if (t.text == "at" || t.text == "after") {
        if (auto r = controller(parent); !r) return r;
      } else {
        return expected("a statement ('at', 'after', 'blender')");
      }
    }
  }

  Status blender(BlenderId parent, std::size_t depth) {
    const Token head = next();
    if (depth >= kMaxDepth) return error_at(head, ErrorCode::unsupported, "blenders nest deeper than 16");
    BlenderSpec spec;
    while (peek().kind == Tok::word) {
      const Token key = next();
      if (!accept(Tok::equals)) return expected("'=' after '" + std::string(key.text) + "'");
      if (key.text == "name") {
        if (peek().kind != Tok::word) return expected("a blender name");
        spec.label = std::string(next().text);
      } else if (key.text == "priority") {
        auto v = number("a priority");
        if (!v) return std::unexpected(v.error());
        if (std::abs(*v) > 1e6) return error_at(key, ErrorCode::bad_value, "priority beyond 1e6");
        spec.priority = static_cast<int>(*v);
      } else if (key.text == "weight") {
        auto v = number("a weight in [0, 1]");
        if (!v) return std::unexpected(v.error());
        spec.weight = static_cast<float>(*v);
      } else {
        return error_at(key, ErrorCode::syntax,
                        "found '" + std::string(key.text) + "', expected name=, priority=, weight= or '{'");
      }
    }
    if (!accept(Tok::lbrace)) return expected("'{' opening the blender");
    auto id = timeline_.add_blender(parent, spec);
    if (!id) return error_at(head, id.error().code, id.error().message);
    if (auto r = block(*id, depth + 1); !r) return r;
    if (!accept(Tok::rbrace)) return expected("'}' closing the blender opened at " + where(head));
    return end_of_line();
  }

  Status controller(BlenderId parent) {
    const Token head = next();
    double start = 0.0;
    if (head.text == "at") {
      const bool relative = peek().kind == Tok::word && !peek().text.empty() && peek().text.front() == '+';
      auto t = number("a time in seconds (or +seconds)");
      if (!t) return std::unexpected(t.error());
      start = relative ? last_start_ + *t : *t;
    } else {  // after [gap]
      double gap = 0.0;
      if (peek().kind == Tok::word && peek().text != "play" && peek().text != "ik" && peek().text != "idle" &&
          peek().text != "keys") {
        auto g = number("a gap in seconds or a controller");
        if (!g) return std::unexpected(g.error());
        gap = *g;
      }
      if (!std::isfinite(last_end_))
        return error_at(head, ErrorCode::bad_value,
                        "'after' needs a previous play controller with a finite end");
      start = last_end_ + gap;
    }
    if (std::abs(start) > 1e7) return error_at(head, ErrorCode::bad_value, "start time beyond 1e7 s");
    const Token kind = peek();
    if (kind.kind != Tok::word) return expected("a controller ('play', 'ik', 'idle', 'keys')");
    next();
    ControllerSpec spec;
    spec.start = start;
    bool parts_given = false;
    if (kind.text == "play") {
      const std::size_t ref_begin = pos_;
      auto m = motion_ref();
      if (!m) return std::unexpected(m.error());
      for (std::size_t i = ref_begin; i < pos_; ++i) spec.label += tokens_[i].text;
      PlaybackParams p;
      p.motion = *m;
      spec.parts = m->parts;
      spec.params = p;
    } else if (kind.text == "ik") {
      IkParams p;
      const Token side = peek();
      if (side.kind == Tok::word && (side.text == "RightUpper" || side.text == "LeftUpper")) {
        p.side = side.text == "RightUpper" ? Side::right : Side::left;
        spec.parts = part_bit(p.side == Side::right ? BodyPart::RightUpper : BodyPart::LeftUpper);
        next();
      } else {
        return expected("RightUpper or LeftUpper after 'ik'");
      }
      spec.label = "ik";
      spec.params = p;
    } else if (kind.text == "idle") {
      spec.label = "idle";
      spec.parts = kAllPartsMask;
      spec.params = IdleControl{};
    } else if (kind.text == "keys") {
      spec.label = "keys";
      spec.params = KeyframeParams{};
    } else {
      return error_at(
          kind, ErrorCode::syntax,
          "found '" + std::string(kind.text) + "', expected a controller ('play', 'ik', 'idle', 'keys')");
    }
    bool target_given = false;
    while (peek().kind == Tok::word) {
      const Token key = next();
      if (!accept(Tok::equals)) return expected("'=' after '" + std::string(key.text) + "'");
      if (auto r = option(key, spec, parts_given, target_given); !r) return r;
    }
    if (std::holds_alternative<IkParams>(spec.params) && !target_given)
      return error_at(kind, ErrorCode::syntax, "'ik' needs target=(x,y,z)");
    if (std::holds_alternative<KeyframeParams>(spec.params)) {
      if (!parts_given) return error_at(kind, ErrorCode::syntax, "'keys' needs parts=");
      if (auto r = keys(std::get<KeyframeParams>(spec.params)); !r) return r;
    } else if (auto r = end_of_line(); !r) {
      return r;
    }
    if (spec.parts == 0)
      return error_at(kind, ErrorCode::bad_value, "the controller drives no body part: give parts=");
    auto id = timeline_.add_controller(parent, std::move(spec));
    if (!id) return error_at(kind, id.error().code, id.error().message);
    // 'after' and 'at +' count from the previous play controller: the signs form the stream, IK,
    // keys and idle are laid over it.
    if (std::holds_alternative<PlaybackParams>(timeline_.controller(*id).spec->params)) {
      last_start_ = timeline_.controller(*id).start;
      last_end_ = timeline_.controller(*id).end;
    }
    return {};
  }

  Status option(const Token& key, ControllerSpec& spec, bool& parts_given, bool& target_given) {
    const std::string_view k = key.text;
    auto* play = std::get_if<PlaybackParams>(&spec.params);
    auto* ik = std::get_if<IkParams>(&spec.params);
    auto* idle = std::get_if<IdleControl>(&spec.params);
    auto* keyed = std::get_if<KeyframeParams>(&spec.params);
    auto bad = [&] {
      return error_at(key, ErrorCode::syntax,
                      "option '" + std::string(k) + "' does not apply to this controller");
    };
    auto num = [&](double& out, const char* what) -> Status {
      auto v = number(what);
      if (!v) return std::unexpected(v.error());
      out = *v;
      return {};
    };
    double v = 0.0;
    if (k == "parts") {
      if (ik) return bad();
      auto m = parts();
      if (!m) return std::unexpected(m.error());
      spec.parts = *m;
      parts_given = true;
      return {};
    }
    if (k == "fade") {
      auto p = pair();
      if (!p) return std::unexpected(p.error());
      spec.fade_in = p->first;
      spec.fade_out = p->second;
      return {};
    }
    if (k == "dur") return num(spec.duration, "a duration in seconds");
    if (k == "weight") {
      if (auto r = num(v, "a weight in [0, 1]"); !r) return r;
      spec.weight = static_cast<float>(v);
      return {};
    }
    if (k == "priority") {
      if (auto r = num(v, "a priority"); !r) return r;
      if (std::abs(v) > 1e6) return error_at(key, ErrorCode::bad_value, "priority beyond 1e6");
      spec.priority = static_cast<int>(v);
      return {};
    }
    if (k == "curve") {
      if (accept_word("linear"))
        spec.curve = FadeCurve::linear;
      else if (accept_word("smooth"))
        spec.curve = FadeCurve::smooth;
      else
        return expected("linear or smooth");
      return {};
    }
    if (k == "weights") {
      do {
        auto j = joint();
        if (!j) return std::unexpected(j.error());
        if (!accept(Tok::colon)) return expected("':' between a joint and its weight");
        auto w = number("a joint weight in [0, 1]");
        if (!w) return std::unexpected(w.error());
        spec.joint_weights.emplace_back(*j, static_cast<float>(*w));
      } while (accept(Tok::comma));
      return {};
    }
    if (play) {
      if (k == "style") {
        if (accept_word("once"))
          play->style = PlayStyle::once;
        else if (accept_word("repeat"))
          play->style = PlayStyle::repeat;
        else if (accept_word("reverse"))
          play->style = PlayStyle::reverse;
        else
          return expected("once, repeat or reverse");
        return {};
      }
      if (k == "speed") return num(play->speed, "a speed > 0");
      if (k == "trim") {
        auto p = pair();
        if (!p) return std::unexpected(p.error());
        play->trim_in = p->first;
        play->trim_out = p->second;
        return {};
      }
      if (k == "repeat") {
        auto n = integer("a repeat count >= 1");
        if (!n) return std::unexpected(n.error());
        if (*n == 0 || *n > 10000)
          return error_at(key, ErrorCode::bad_value, "repeat count must be in 1..10000");
        play->repeat_count = static_cast<std::uint32_t>(*n);
        play->style = PlayStyle::repeat;
        return {};
      }
    }
    if (ik) {
      if (k == "target" || k == "pole") {
        auto p = vec3();
        if (!p) return std::unexpected(p.error());
        if (k == "target") {
          ik->target = *p;
          target_given = true;
        } else {
          ik->pole = *p;
        }
        return {};
      }
    }
    if (idle) {
      if (k == "seed") {
        auto n = integer("a seed (unsigned integer)");
        if (!n) return std::unexpected(n.error());
        idle->params.seed = *n;
        return {};
      }
      float* f = k == "breath"  ? &idle->params.breath_degrees
                 : k == "sway"  ? &idle->params.sway_cm
                 : k == "blink" ? &idle->params.blink_interval
                                : nullptr;
      if (f) {
        if (auto r = num(v, "a number >= 0"); !r) return r;
        if (v < 0.0 || v > 1e4) return error_at(key, ErrorCode::bad_value, "value must be in [0, 1e4]");
        *f = static_cast<float>(v);
        return {};
      }
      if (k == "base") {
        auto m = motion_ref();
        if (!m) return std::unexpected(m.error());
        idle->base = *m;
        return {};
      }
    }
    if (keyed && k == "interp") {
      if (accept_word("slerp"))
        keyed->interp = KeyInterp::slerp;
      else if (accept_word("squad"))
        keyed->interp = KeyInterp::squad;
      else
        return expected("slerp or squad");
      return {};
    }
    return bad();
  }

  // { key T Joint=(x,y,z) ... } with one key per line.
  Status keys(KeyframeParams& k) {
    if (!accept(Tok::lbrace)) return expected("'{' opening the keys");
    const Token open = tokens_[pos_ - 1];
    if (auto r = end_of_line(); !r) return r;
    for (;;) {
      skip_newlines();
      if (accept(Tok::rbrace)) break;
      if (!accept_word("key")) return expected("'key' or '}' closing the keys opened at " + where(open));
      KeyPose pose;
      auto t = number("a key time in seconds");
      if (!t) return std::unexpected(t.error());
      pose.time = *t;
      while (peek().kind == Tok::word) {
        auto j = joint();
        if (!j) return std::unexpected(j.error());
        if (!accept(Tok::equals)) return expected("'=' after the joint");
        auto e = vec3();
        if (!e) return std::unexpected(e.error());
        pose.joints.push_back({*j, detail::from_euler_degrees(*e)});
      }
      if (pose.joints.empty()) return expected("Joint=(x,y,z) rotations in degrees");
      if (k.keys.size() >= 4096) return error_at(open, ErrorCode::unsupported, "more than 4096 keys");
      k.keys.push_back(std::move(pose));
      if (auto r = end_of_line(); !r) return r;
    }
    if (k.keys.empty()) return error_at(open, ErrorCode::syntax, "'keys' needs at least one key");
    return end_of_line();
  }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  const Skeleton& skeleton_;
  const ScriptOptions& options_;
  Timeline timeline_;
  double last_start_ = 0.0;
  double last_end_ = 0.0;
};

}  // namespace

Result<Timeline> parse_script(std::string_view text, const Skeleton& skeleton, const ScriptOptions& options) {
  Parser parser(text, skeleton, options);
  return parser.run();
}

GlossLookup index_lookup(const index::GlossIndex& index, double rate) {
  return [&index, rate](std::string_view gloss, std::uint32_t instance) -> std::optional<MotionRef> {
    const auto found = index.find(gloss);
    if (instance >= found.size()) return std::nullopt;
    const index::MotionId& m = found[instance];
    return MotionRef{m.sequence, m.frame_in, m.frame_out, rate, m.parts};
  };
}

}  // namespace signcom::anim
