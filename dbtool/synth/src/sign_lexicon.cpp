// Reads the sign description file with toml++; every reference (handshape, location, expression,
// blendshape name) is resolved here so that the synthesis never meets an unknown name.

#include "sign_lexicon.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <toml++/toml.h>
#include <glm/geometric.hpp>

#include "signcom/synth/face_rig.h"

namespace signcom::synth {
namespace {

std::string where_of(std::string_view source, const toml::node& node) {
  const auto& src = node.source();
  return std::string(source) + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
}

int blendshape_index(std::string_view name) {
  const auto names = arkit_blendshape_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

Result<glm::vec3> read_vec3(const toml::node& node, std::string_view source) {
  const toml::array* a = node.as_array();
  if (a == nullptr || a->size() != 3)
    return fail(ErrorCode::bad_value, where_of(source, node), "expected [x, y, z]");
  glm::vec3 v{0.0f};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto d = (*a)[i].value<double>();
    if (!d || !std::isfinite(*d))
      return fail(ErrorCode::bad_value, where_of(source, node), "expected three numbers");
    v[static_cast<int>(i)] = static_cast<float>(*d);
  }
  return v;
}

Result<std::array<float, 5>> read_five(const toml::node* node, std::string_view source,
                                       std::string_view what) {
  std::array<float, 5> out{};
  const toml::array* a = node != nullptr ? node->as_array() : nullptr;
  if (a == nullptr || a->size() != 5)
    return fail(ErrorCode::bad_value, node != nullptr ? where_of(source, *node) : std::string(source),
                std::string(what) + ": expected five numbers [thumb, index, middle, ring, pinky]");
  for (std::size_t i = 0; i < 5; ++i) {
    const auto d = (*a)[i].value<double>();
    if (!d || *d < 0.0 || *d > 1.0)
      return fail(ErrorCode::bad_value, where_of(source, *node),
                  std::string(what) + ": expected values in [0, 1]");
    out[i] = static_cast<float>(*d);
  }
  return out;
}

// The one or two names of a field that is a string or an array of two strings.
Result<std::pair<std::string, std::string>> read_one_or_two(const toml::table& t, std::string_view key,
                                                            std::string_view source,
                                                            const toml::node& owner) {
  const toml::node* n = t.get(key);
  if (n == nullptr)
    return fail(ErrorCode::not_found, where_of(source, owner), "missing field '" + std::string(key) + "'");
  if (auto s = n->value<std::string>()) return std::pair{*s, *s};
  const toml::array* a = n->as_array();
  if (a != nullptr && a->size() == 2) {
    auto s0 = (*a)[0].value<std::string>();
    auto s1 = (*a)[1].value<std::string>();
    if (s0 && s1) return std::pair{*s0, *s1};
  }
  return fail(ErrorCode::bad_value, where_of(source, *n),
              "'" + std::string(key) + "': expected a name or [start, end]");
}

std::string str_or(const toml::table& t, std::string_view key, std::string fallback) {
  return t.get(key) != nullptr ? t[key].value_or(fallback) : fallback;
}

Result<void> parse_sign(SignLexicon& lex, const std::string& gloss, const toml::table& t,
                        std::string_view source) {
  SignDescription s;
  s.gloss = gloss;
  const std::string where = where_of(source, t);
  s.gram_class = str_or(t, "class", "");
  if (s.gram_class.empty()) return fail(ErrorCode::not_found, where, "sign " + gloss + ": missing 'class'");
  const std::string hands = str_or(t, "hands", "one");
  if (hands == "one")
    s.hands = SignHands::one;
  else if (hands == "symmetric")
    s.hands = SignHands::symmetric;
  else if (hands == "alternating")
    s.hands = SignHands::alternating;
  else if (hands == "dominant_weak")
    s.hands = SignHands::dominant_weak;
  else
    return fail(
        ErrorCode::bad_value, where,
        "sign " + gloss + ": hands '" + hands + "', expected one|symmetric|alternating|dominant_weak");

  auto hs = read_one_or_two(t, "handshape", source, t);
  if (!hs) return std::unexpected(hs.error());
  s.handshape_start = hs->first;
  s.handshape_end = hs->second;
  for (const std::string& h : {s.handshape_start, s.handshape_end})
    if (!lex.handshapes.contains(h))
      return fail(ErrorCode::not_found, where, "sign " + gloss + ": unknown handshape '" + h + "'");
  auto loc = read_one_or_two(t, "location", source, t);
  if (!loc) return std::unexpected(loc.error());
  s.location_start = loc->first;
  s.location_end = loc->second;
  for (const std::string& l : {s.location_start, s.location_end})
    if (!lex.locations.contains(l))
      return fail(ErrorCode::not_found, where, "sign " + gloss + ": unknown location '" + l + "'");
  s.start = lex.locations[s.location_start];
  s.end = lex.locations[s.location_end];
  s.has_end_location = s.location_start != s.location_end;

  static constexpr std::pair<std::string_view, SignMovement> kMovements[] = {
      {"hold", SignMovement::hold},         {"point", SignMovement::point},
      {"straight", SignMovement::straight}, {"arc", SignMovement::arc},
      {"circle", SignMovement::circle},     {"repeated", SignMovement::repeated},
      {"zigzag", SignMovement::zigzag},     {"wiggle", SignMovement::wiggle},
      {"twist", SignMovement::twist}};
  const std::string mov = str_or(t, "movement", "hold");
  bool found = false;
  for (const auto& [name, m] : kMovements)
    if (name == mov) {
      s.movement = m;
      found = true;
    }
  if (!found) return fail(ErrorCode::bad_value, where, "sign " + gloss + ": unknown movement '" + mov + "'");

  auto dir_field = [&](std::string_view key, std::string fallback, glm::vec3& out,
                       std::string* name) -> Result<void> {
    const std::string words = str_or(t, key, fallback);
    auto d = parse_direction(words, where);
    if (!d) return std::unexpected(d.error());
    out = *d;
    if (name != nullptr) *name = words;
    return {};
  };
  if (auto r = dir_field("direction", s.has_end_location ? "out" : "out", s.direction, nullptr); !r) return r;
  if (s.has_end_location && t.get("direction") == nullptr && glm::length(s.end - s.start) > 1e-3f)
    s.direction = glm::normalize(s.end - s.start);
  if (auto r = dir_field("palm", "down", s.palm, &s.palm_name); !r) return r;
  if (auto r = dir_field("fingers", "out", s.fingers, &s.fingers_name); !r) return r;
  s.size = static_cast<float>(t["size"].value_or(0.0));
  s.repeat = static_cast<int>(t["repeat"].value_or(std::int64_t{1}));
  s.duration = static_cast<float>(t["duration"].value_or(0.5));
  if (s.size < 0.0f || s.size > 60.0f || s.repeat < 1 || s.repeat > 8 || s.duration < 0.1f ||
      s.duration > 3.0f)
    return fail(ErrorCode::bad_value, where,
                "sign " + gloss + ": size in [0, 60] cm, repeat in [1, 8], duration in [0.1, 3] s expected");
  s.plane = str_or(t, "plane", "front");
  if (s.plane != "front" && s.plane != "horizontal" && s.plane != "side")
    return fail(ErrorCode::bad_value, where,
                "sign " + gloss + ": plane '" + s.plane + "', expected front|horizontal|side");

  if (s.hands == SignHands::dominant_weak) {
    s.weak_handshape = str_or(t, "weak_handshape", "flat");
    s.weak_location_name = str_or(t, "weak_location", "neutral");
    if (!lex.handshapes.contains(s.weak_handshape))
      return fail(ErrorCode::not_found, where,
                  "sign " + gloss + ": unknown weak_handshape '" + s.weak_handshape + "'");
    if (!lex.locations.contains(s.weak_location_name))
      return fail(ErrorCode::not_found, where,
                  "sign " + gloss + ": unknown weak_location '" + s.weak_location_name + "'");
    s.weak_location = lex.locations[s.weak_location_name];
    if (auto r = dir_field("weak_palm", "up", s.weak_palm, nullptr); !r) return r;
    if (auto r = dir_field("weak_fingers", "out", s.weak_fingers, nullptr); !r) return r;
  }
  if (const toml::node* f = t.get("face")) {
    if (auto one = f->value<std::string>())
      s.face.push_back(*one);
    else if (const toml::array* a = f->as_array())
      for (const auto& e : *a)
        if (auto v = e.value<std::string>()) s.face.push_back(*v);
  }
  for (const std::string& e : s.face)
    if (!lex.expressions.contains(e))
      return fail(ErrorCode::not_found, where, "sign " + gloss + ": unknown expression '" + e + "'");
  s.head = str_or(t, "head", "");
  if (!s.head.empty() && s.head != "nod" && s.head != "shake" && s.head != "tilt" && s.head != "forward")
    return fail(ErrorCode::bad_value, where,
                "sign " + gloss + ": head '" + s.head + "', expected nod|shake|tilt|forward");
  s.gaze = str_or(t, "gaze", "");
  lex.sign_order.push_back(gloss);
  lex.signs.emplace(gloss, std::move(s));
  return {};
}

}  // namespace

Result<glm::vec3> parse_direction(std::string_view words, std::string_view where) {
  glm::vec3 v{0.0f};
  std::size_t pos = 0;
  while (pos <= words.size()) {
    std::size_t plus = words.find('+', pos);
    if (plus == std::string_view::npos) plus = words.size();
    const std::string_view w = words.substr(pos, plus - pos);
    if (w == "up")
      v.y += 1.0f;
    else if (w == "down")
      v.y -= 1.0f;
    else if (w == "in")
      v.z -= 1.0f;
    else if (w == "out")
      v.z += 1.0f;
    else if (w == "contra")
      v.x += 1.0f;
    else if (w == "ipsi")
      v.x -= 1.0f;
    else
      return fail(
          ErrorCode::bad_value, std::string(where),
          "direction word '" + std::string(w) + "', expected up|down|in|out|contra|ipsi joined by '+'");
    pos = plus + 1;
  }
  if (glm::length(v) < 1e-3f)
    return fail(ErrorCode::bad_value, std::string(where),
                "direction '" + std::string(words) + "' cancels out");
  return glm::normalize(v);
}

Result<SignLexicon> parse_sign_lexicon(std::string_view toml_text, std::string_view source) {
  // This toml++ build reports syntax errors by exception; it is caught here and never escapes.
  toml::table root;
  try {
    root = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    return fail(ErrorCode::syntax,
                std::string(source) + ":" + std::to_string(e.source().begin.line) + ":" +
                    std::to_string(e.source().begin.column),
                std::string(e.description()));
  }
  SignLexicon lex;
  const toml::table* locs = root["locations"].as_table();
  const toml::table* shapes = root["handshapes"].as_table();
  const toml::table* exprs = root["expressions"].as_table();
  const toml::table* signs = root["signs"].as_table();
  if (locs == nullptr || shapes == nullptr || exprs == nullptr || signs == nullptr)
    return fail(ErrorCode::not_found, std::string(source),
                "expected tables [locations], [handshapes], [expressions] and [signs]");
  for (const auto& [key, node] : *locs) {
    auto v = read_vec3(node, source);
    if (!v) return std::unexpected(v.error());
    lex.locations.emplace(std::string(key.str()), *v);
  }
  for (const auto& [key, node] : *shapes) {
    const toml::table* t = node.as_table();
    if (t == nullptr)
      return fail(ErrorCode::bad_value, where_of(source, node), "handshape: expected a table");
    Handshape h;
    auto base = read_five(t->get("base"), source, "base");
    if (!base) return std::unexpected(base.error());
    auto curl = read_five(t->get("curl"), source, "curl");
    if (!curl) return std::unexpected(curl.error());
    h.base = *base;
    h.curl = *curl;
    h.spread = static_cast<float>((*t)["spread"].value_or(0.0));
    h.thumb = static_cast<float>((*t)["thumb"].value_or(0.0));
    lex.handshapes.emplace(std::string(key.str()), h);
  }
  for (const auto& [key, node] : *exprs) {
    const toml::table* t = node.as_table();
    if (t == nullptr)
      return fail(ErrorCode::bad_value, where_of(source, node), "expression: expected a table");
    Expression e;
    for (const auto& [bs, w] : *t) {
      const int idx = blendshape_index(bs.str());
      const auto weight = w.value<double>();
      if (idx < 0)
        return fail(ErrorCode::not_found, where_of(source, w),
                    "unknown ARKit blendshape '" + std::string(bs.str()) + "'");
      if (!weight || *weight < 0.0 || *weight > 1.0)
        return fail(ErrorCode::bad_value, where_of(source, w),
                    "blendshape weight: expected a number in [0, 1]");
      e.emplace_back(idx, static_cast<float>(*weight));
    }
    lex.expressions.emplace(std::string(key.str()), std::move(e));
  }
  for (const auto& [key, node] : *signs) {
    const toml::table* t = node.as_table();
    if (t == nullptr) return fail(ErrorCode::bad_value, where_of(source, node), "sign: expected a table");
    if (auto r = parse_sign(lex, std::string(key.str()), *t, source); !r) return std::unexpected(r.error());
  }
  if (const toml::array* takes = root["takes"].as_array()) {
    for (const auto& node : *takes) {
      const toml::table* t = node.as_table();
      if (t == nullptr) return fail(ErrorCode::bad_value, where_of(source, node), "take: expected a table");
      SignTake take;
      take.name = (*t)["name"].value_or(std::string());
      take.title = (*t)["title"].value_or(std::string());
      if (take.name.empty())
        return fail(ErrorCode::not_found, where_of(source, node), "take: missing 'name'");
      if (const toml::array* u = (*t)["utterances"].as_array())
        for (const auto& e : *u)
          if (auto v = e.value<std::string>()) take.utterances.push_back(*v);
      if (take.utterances.empty())
        return fail(ErrorCode::not_found, where_of(source, node), "take " + take.name + ": no utterances");
      lex.takes.push_back(std::move(take));
    }
  }
  if (const toml::table* ft = root["face_training"].as_table()) {
    const double secs = (*ft)["seconds"].value_or(40.0);
    if (!(secs >= 1.0 && secs <= 120.0))
      return fail(ErrorCode::bad_value, where_of(source, *ft),
                  "[face_training] seconds: expected a number in [1, 120]");
    lex.face_training_seconds = static_cast<float>(secs);
  }
  if (lex.takes.empty())
    return fail(ErrorCode::not_found, std::string(source), "expected at least one [[takes]] entry");
  return lex;
}

Result<SignLexicon> load_sign_lexicon(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::not_found, path.string(), "cannot open the sign description file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_sign_lexicon(ss.str(), path.string());
}

}  // namespace signcom::synth
