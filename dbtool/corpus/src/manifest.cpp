// corpus.toml parsing with toml++: strict about keys, types and ranges.

#include "signcom/corpus/manifest.h"

#include <toml++/toml.h>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <optional>
#include <set>
#include <sstream>

namespace signcom::corpus {

std::string Manifest::where(SourceLine at) const {
  return path.string() + ":" + std::to_string(at.line) + ":" + std::to_string(at.column);
}

bool glob_match(std::string_view pattern, std::string_view name) {
  // Iterative matcher with one backtrack point for the last '*': linear in practice.
  std::size_t p = 0, n = 0, star = std::string_view::npos, mark = 0;
  while (n < name.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == name[n])) {
      ++p, ++n;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++, mark = n;
    } else if (star != std::string_view::npos) {
      p = star + 1, n = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

namespace {

std::string_view type_name(toml::node_type t) {
  switch (t) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

SourceLine line_of(const toml::source_region& r) {
  return {static_cast<std::uint32_t>(r.begin.line), static_cast<std::uint32_t>(r.begin.column)};
}

class ManifestParser {
 public:
  explicit ManifestParser(Manifest& m) : m_(m) {}

  Result<void> run(const toml::table& root) {
    if (auto r = keys(root, "the manifest",
                      {"corpus", "take", "lexicon", "parts", "face", "tiers", "quantisation"});
        !r)
      return r;
    if (auto r = corpus(root); !r) return r;
    if (auto r = takes(root); !r) return r;
    if (auto r = lexicons(root); !r) return r;
    if (m_.takes.empty() && m_.lexicons.empty())
      return error(ErrorCode::not_found, root.source(),
                   "no [[take]] and no [[lexicon]], expected at least one");
    if (auto r = parts(root); !r) return r;
    if (auto r = face(root); !r) return r;
    if (auto r = tiers(root); !r) return r;
    return quantisation(root);
  }

 private:
  std::unexpected<Error> error(ErrorCode code, const toml::source_region& at, const std::string& msg) const {
    return fail(code, m_.where(line_of(at)), msg);
  }

  // Every key of `t` must be in `allowed`: a typo is an error naming the key.
  Result<void> keys(const toml::table& t, std::string_view ctx,
                    std::initializer_list<std::string_view> allowed) {
    for (const auto& [key, node] : t) {
      bool ok = false;
      for (std::string_view a : allowed) ok = ok || key.str() == a;
      if (ok) continue;
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "'" : ", '") + std::string(a) + "'";
      return error(ErrorCode::bad_value, key.source(),
                   "unknown key '" + std::string(key.str()) + "' in " + std::string(ctx) +
                       ", expected one of " + list);
    }
    return {};
  }

  // The table at `t[key]`, nullptr when absent; an error when present but not a table.
  Result<const toml::table*> table(const toml::table& t, std::string_view key, std::string_view ctx) {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    if (!n->is_table())
      return error(ErrorCode::bad_value, n->source(),
                   "key '" + std::string(key) + "' in " + std::string(ctx) + ": found " +
                       std::string(type_name(n->type())) + ", expected a table");
    return n->as_table();
  }

  // An array of tables at `t[key]` (empty when absent).
  Result<std::vector<const toml::table*>> table_array(const toml::table& t, std::string_view key,
                                                      std::string_view ctx) {
    std::vector<const toml::table*> out;
    const toml::node* n = t.get(key);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a)
      return error(ErrorCode::bad_value, n->source(),
                   "key '" + std::string(key) + "' in " + std::string(ctx) + ": found " +
                       std::string(type_name(n->type())) + ", expected an array of tables ([[" +
                       std::string(key) + "]])");
    for (const toml::node& e : *a) {
      if (!e.is_table())
        return error(ErrorCode::bad_value, e.source(),
                     "element of '" + std::string(key) + "' in " + std::string(ctx) + ": found " +
                         std::string(type_name(e.type())) + ", expected a table");
      out.push_back(e.as_table());
    }
    return out;
  }

  Result<std::optional<std::string>> string(const toml::table& t, std::string_view key, std::string_view ctx,
                                            bool required, bool allow_empty = false) {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required)
        return error(ErrorCode::not_found, t.source(),
                     "missing key '" + std::string(key) + "' in " + std::string(ctx) + ", expected a string");
      return std::optional<std::string>{};
    }
    const auto* s = n->as_string();
    if (!s)
      return error(ErrorCode::bad_value, n->source(),
                   "key '" + std::string(key) + "' in " + std::string(ctx) + ": found " +
                       std::string(type_name(n->type())) + ", expected a string");
    if (s->get().empty() && !allow_empty)
      return error(ErrorCode::bad_value, n->source(),
                   "key '" + std::string(key) + "' in " + std::string(ctx) +
                       ": found an empty string, expected "
                       "a non-empty one");
    return std::optional<std::string>{s->get()};
  }

  Result<std::optional<double>> number(const toml::table& t, std::string_view key, std::string_view ctx,
                                       bool required) {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required)
        return error(ErrorCode::not_found, t.source(),
                     "missing key '" + std::string(key) + "' in " + std::string(ctx) + ", expected a number");
      return std::optional<double>{};
    }
    double v = 0.0;
    if (const auto* i = n->as_integer())
      v = static_cast<double>(i->get());
    else if (const auto* f = n->as_floating_point())
      v = f->get();
    else
      return error(ErrorCode::bad_value, n->source(),
                   "key '" + std::string(key) + "' in " + std::string(ctx) + ": found " +
                       std::string(type_name(n->type())) + ", expected a number");
    if (!std::isfinite(v))
      return error(ErrorCode::bad_value, n->source(),
                   "key '" + std::string(key) + "' in " + std::string(ctx) + ": found a non-finite number");
    return std::optional<double>{v};
  }

  Result<void> integer(const toml::table& t, std::string_view key, std::string_view ctx, int lo, int hi,
                       int& out) {
    const toml::node* n = t.get(key);
    if (!n) return {};
    const auto* i = n->as_integer();
    if (!i || i->get() < lo || i->get() > hi) {
      const std::string found =
          i ? "found " + std::to_string(i->get()) : "found " + std::string(type_name(n->type()));
      return error(ErrorCode::bad_value, n->source(),
                   "key '" + std::string(key) + "' in " + std::string(ctx) + ": " + found +
                       ", expected an integer " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    out = static_cast<int>(i->get());
    return {};
  }

  // A non-empty array of non-empty strings.
  Result<std::vector<std::pair<std::string, SourceLine>>> strings(const toml::table& t, std::string_view key,
                                                                  std::string_view ctx) {
    std::vector<std::pair<std::string, SourceLine>> out;
    const toml::node* n = t.get(key);
    const std::string what = "key '" + std::string(key) + "' in " + std::string(ctx);
    if (!n)
      return error(ErrorCode::not_found, t.source(), "missing " + what + ", expected an array of strings");
    const toml::array* a = n->as_array();
    if (!a)
      return error(ErrorCode::bad_value, n->source(),
                   what + ": found " + std::string(type_name(n->type())) + ", expected an array of strings");
    if (a->empty()) return error(ErrorCode::bad_value, n->source(), what + ": found an empty array");
    for (const toml::node& e : *a) {
      const auto* s = e.as_string();
      if (!s || s->get().empty())
        return error(ErrorCode::bad_value, e.source(),
                     what + ": found " +
                         (s ? std::string("an empty string") : std::string(type_name(e.type()))) +
                         ", expected a non-empty string");
      out.emplace_back(s->get(), line_of(e.source()));
    }
    return out;
  }

  // Key 'parts': the union of the named parts (leaf names, "UpperBody", "All").
  Result<PartMask> part_mask(const toml::table& t, std::string_view ctx) {
    auto names = strings(t, "parts", ctx);
    if (!names) return std::unexpected(names.error());
    PartMask parts = 0;
    for (const auto& [name, at] : *names) {
      const auto mask = parse_part_mask(name);
      if (!mask)
        return fail(ErrorCode::bad_value, m_.where(at),
                    "key 'parts' in " + std::string(ctx) + ": found '" + name +
                        "', expected a leaf part name, \"UpperBody\" or \"All\"");
      parts = static_cast<PartMask>(parts | *mask);
    }
    return parts;
  }

  std::filesystem::path resolve(const std::string& p) const {
    const std::filesystem::path path(p);
    return path.is_absolute() ? path : m_.dir / path;
  }

  Result<void> corpus(const toml::table& root) {
    auto t = table(root, "corpus", "the manifest");
    if (!t) return std::unexpected(t.error());
    if (!*t)
      return error(ErrorCode::not_found, root.source(), "missing table [corpus], expected name and rate");
    const toml::table& c = **t;
    if (auto r = keys(c, "[corpus]", {"name", "unit", "rate", "skeleton"}); !r) return r;
    auto skeleton = string(c, "skeleton", "[corpus]", false);
    if (!skeleton) return std::unexpected(skeleton.error());
    if (*skeleton) m_.skeleton = resolve(**skeleton);
    auto name = string(c, "name", "[corpus]", true);
    if (!name) return std::unexpected(name.error());
    m_.name = **name;
    auto unit = string(c, "unit", "[corpus]", false);
    if (!unit) return std::unexpected(unit.error());
    if (*unit) {
      if (**unit != "mm" && **unit != "cm" && **unit != "m")
        return error(ErrorCode::bad_value, c.get("unit")->source(),
                     "key 'unit' in [corpus]: found '" + **unit + "', expected \"mm\", \"cm\" or \"m\"");
      m_.unit = **unit;
    }
    auto rate = number(c, "rate", "[corpus]", true);
    if (!rate) return std::unexpected(rate.error());
    if (**rate <= 0.0 || **rate > 10000.0)
      return error(ErrorCode::bad_value, c.get("rate")->source(),
                   "key 'rate' in [corpus]: found " + std::to_string(**rate) +
                       ", expected frames per second in (0, 10000]");
    m_.rate = **rate;
    return {};
  }

  Result<void> takes(const toml::table& root) {
    auto list = table_array(root, "take", "the manifest");
    if (!list) return std::unexpected(list.error());
    std::set<std::string> names;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *(*list)[i];
      const std::string ctx = "[[take]] " + std::to_string(i + 1);
      if (auto r = keys(t, ctx,
                        {"name", "bvh", "pose", "c3d", "eaf", "c3d_offset", "eaf_offset", "face_weights",
                         "glosses", "pack"});
          !r)
        return r;
      TakeSpec spec;
      spec.at = line_of(t.source());
      auto name = string(t, "name", ctx, true);
      if (!name) return std::unexpected(name.error());
      spec.name = **name;
      if (!names.insert(spec.name).second)
        return error(
            ErrorCode::bad_value, t.get("name")->source(),
            "key 'name' in " + ctx + ": found '" + spec.name + "' again, expected unique take names");
      auto bvh = string(t, "bvh", ctx, false);
      if (!bvh) return std::unexpected(bvh.error());
      auto pose = string(t, "pose", ctx, false);
      if (!pose) return std::unexpected(pose.error());
      if (!*bvh && !*pose)
        return error(ErrorCode::not_found, t.source(),
                     "missing key 'bvh' in " + ctx + " (or 'pose'), expected one motion file");
      if (*bvh && *pose)
        return error(ErrorCode::bad_value, t.get("pose")->source(),
                     ctx + " has both 'bvh' and 'pose', expected exactly one motion file");
      if (*bvh) spec.bvh = resolve(**bvh);
      if (*pose) spec.pose = resolve(**pose);
      auto eaf = string(t, "eaf", ctx, true);
      if (!eaf) return std::unexpected(eaf.error());
      spec.eaf = resolve(**eaf);
      auto c3d = string(t, "c3d", ctx, false);
      if (!c3d) return std::unexpected(c3d.error());
      if (*c3d) spec.c3d = resolve(**c3d);
      auto fw = string(t, "face_weights", ctx, false);
      if (!fw) return std::unexpected(fw.error());
      if (*fw) spec.face_weights = resolve(**fw);
      auto c3d_off = number(t, "c3d_offset", ctx, false);
      if (!c3d_off) return std::unexpected(c3d_off.error());
      if (*c3d_off) {
        if (spec.c3d.empty())
          return error(ErrorCode::bad_value, t.get("c3d_offset")->source(),
                       "key 'c3d_offset' in " + ctx + " without a 'c3d' file, expected 'c3d' too");
        spec.c3d_offset = **c3d_off;
      }
      auto eaf_off = number(t, "eaf_offset", ctx, false);
      if (!eaf_off) return std::unexpected(eaf_off.error());
      if (*eaf_off) spec.eaf_offset = **eaf_off;
      if (const toml::node* pk = t.get("pack")) {
        const auto* b = pk->as_boolean();
        if (!b)
          return error(ErrorCode::bad_value, pk->source(),
                       "key 'pack' in " + ctx + ": found " + std::string(type_name(pk->type())) +
                           ", expected true or false");
        spec.pack = b->get();
      }
      if (t.get("glosses")) {
        auto gl = strings(t, "glosses", ctx);
        if (!gl) return std::unexpected(gl.error());
        spec.glosses_at = line_of(t.get("glosses")->source());
        for (const auto& [gloss, at] : *gl) spec.glosses.push_back(gloss);
        if (!spec.pack)
          return error(ErrorCode::bad_value, t.get("glosses")->source(),
                       ctx +
                           " has both 'glosses' and pack = false, expected one: a take not packed has no "
                           "glosses to keep");
      }
      m_.takes.push_back(std::move(spec));
    }
    return {};
  }

  Result<void> lexicons(const toml::table& root) {
    auto list = table_array(root, "lexicon", "the manifest");
    if (!list) return std::unexpected(list.error());
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *(*list)[i];
      const std::string ctx = "[[lexicon]] " + std::to_string(i + 1);
      if (auto r = keys(t, ctx, {"dir", "signed_language", "parts", "exclude"}); !r) return r;
      LexiconSpec spec;
      spec.at = line_of(t.source());
      auto dir = string(t, "dir", ctx, true);
      if (!dir) return std::unexpected(dir.error());
      spec.dir = resolve(**dir);
      auto lang = string(t, "signed_language", ctx, false);
      if (!lang) return std::unexpected(lang.error());
      if (*lang) spec.signed_language = **lang;
      if (t.get("parts")) {
        auto mask = part_mask(t, ctx);
        if (!mask) return std::unexpected(mask.error());
        spec.parts = *mask;
      }
      if (t.get("exclude")) {
        auto names = strings(t, "exclude", ctx);
        if (!names) return std::unexpected(names.error());
        for (const auto& [name, at] : *names) spec.exclude.push_back(name);
      }
      m_.lexicons.push_back(std::move(spec));
    }
    return {};
  }

  Result<void> parts(const toml::table& root) {
    auto list = table_array(root, "parts", "the manifest");
    if (!list) return std::unexpected(list.error());
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table& t = *(*list)[i];
      const std::string ctx = "[[parts]] " + std::to_string(i + 1);
      if (auto r = keys(t, ctx, {"part", "joints", "markers"}); !r) return r;
      auto name = string(t, "part", ctx, true);
      if (!name) return std::unexpected(name.error());
      const auto part = parse_body_part(**name);
      if (!part)
        return error(
            ErrorCode::bad_value, t.get("part")->source(),
            "key 'part' in " + ctx + ": found '" + **name +
                "', expected a leaf part (LowerBody, Spine, Head, RightUpper, RightFingers, LeftUpper, "
                "LeftFingers, Face)");
      const bool face = *part == BodyPart::Face;
      const std::string_view want = face ? "markers" : "joints";
      const std::string_view other = face ? "joints" : "markers";
      if (const toml::node* n = t.get(other))
        return error(ErrorCode::bad_value, n->source(),
                     "key '" + std::string(other) + "' in " + ctx + " for part " + **name + ", expected '" +
                         std::string(want) + "' (Face takes marker patterns, other parts joint patterns)");
      auto patterns = strings(t, want, ctx);
      if (!patterns) return std::unexpected(patterns.error());
      for (auto& [pattern, at] : *patterns)
        (face ? m_.marker_rules : m_.joint_rules).push_back({std::move(pattern), *part, at});
    }
    if (m_.joint_rules.empty())
      return error(ErrorCode::not_found, root.source(),
                   "no [[parts]] with joint patterns, expected every joint to be assigned a body part");
    return {};
  }

  Result<void> face(const toml::table& root) {
    auto t = table(root, "face", "the manifest");
    if (!t) return std::unexpected(t.error());
    if (!*t) return {};
    if (auto r = keys(**t, "[face]", {"reference_marker"}); !r) return r;
    auto ref = string(**t, "reference_marker", "[face]", false);
    if (!ref) return std::unexpected(ref.error());
    if (*ref) m_.reference_marker = **ref;
    return {};
  }

  Result<void> tiers(const toml::table& root) {
    auto t = table(root, "tiers", "the manifest");
    if (!t) return std::unexpected(t.error());
    // Lexicons index their rows themselves: a manifest of lexicons only needs no EAF tiers.
    if (!*t && m_.takes.empty()) return {};
    if (!*t)
      return error(ErrorCode::not_found, root.source(), "missing [[tiers.gloss]], expected at least one");
    if (auto r = keys(**t, "[tiers]", {"gloss", "field"}); !r) return r;
    auto gloss = table_array(**t, "gloss", "[tiers]");
    if (!gloss) return std::unexpected(gloss.error());
    if (gloss->empty())
      return error(ErrorCode::not_found, (*t)->source(), "no [[tiers.gloss]], expected at least one");
    std::set<std::string> seen;
    for (std::size_t i = 0; i < gloss->size(); ++i) {
      const toml::table& g = *(*gloss)[i];
      const std::string ctx = "[[tiers.gloss]] " + std::to_string(i + 1);
      if (auto r = keys(g, ctx, {"tier", "parts"}); !r) return r;
      GlossTierSpec spec;
      spec.at = line_of(g.source());
      auto tier = string(g, "tier", ctx, true);
      if (!tier) return std::unexpected(tier.error());
      spec.tier = **tier;
      if (!seen.insert(spec.tier).second)
        return error(ErrorCode::bad_value, g.get("tier")->source(),
                     "key 'tier' in " + ctx + ": found '" + spec.tier + "' again, expected each tier once");
      auto mask = part_mask(g, ctx);
      if (!mask) return std::unexpected(mask.error());
      spec.parts = *mask;
      m_.gloss_tiers.push_back(std::move(spec));
    }
    auto fields = table_array(**t, "field", "[tiers]");
    if (!fields) return std::unexpected(fields.error());
    for (std::size_t i = 0; i < fields->size(); ++i) {
      const toml::table& f = *(*fields)[i];
      const std::string ctx = "[[tiers.field]] " + std::to_string(i + 1);
      if (auto r = keys(f, ctx, {"tier", "field", "gloss_tier"}); !r) return r;
      FieldTierSpec spec;
      spec.at = line_of(f.source());
      auto tier = string(f, "tier", ctx, true);
      if (!tier) return std::unexpected(tier.error());
      spec.tier = **tier;
      if (seen.contains(spec.tier))
        return error(ErrorCode::bad_value, f.get("tier")->source(),
                     "key 'tier' in " + ctx + ": found '" + spec.tier +
                         "', already a gloss or field tier, expected each tier once");
      seen.insert(spec.tier);
      auto field = string(f, "field", ctx, true);
      if (!field) return std::unexpected(field.error());
      spec.field = **field;
      auto gt = string(f, "gloss_tier", ctx, false);
      if (!gt) return std::unexpected(gt.error());
      if (*gt) {
        bool known = false;
        for (const auto& g : m_.gloss_tiers) known = known || g.tier == **gt;
        if (!known)
          return error(ErrorCode::not_found, f.get("gloss_tier")->source(),
                       "key 'gloss_tier' in " + ctx + ": found '" + **gt +
                           "', expected the tier of a [[tiers.gloss]]");
        spec.gloss_tier = **gt;
      }
      m_.field_tiers.push_back(std::move(spec));
    }
    return {};
  }

  Result<void> quantisation(const toml::table& root) {
    auto t = table(root, "quantisation", "the manifest");
    if (!t) return std::unexpected(t.error());
    if (!*t) return {};
    const std::string_view ctx = "[quantisation]";
    if (auto r = keys(**t, ctx, {"rot_bits", "pos_bits", "fragment_frames"}); !r) return r;
    if (auto r = integer(**t, "rot_bits", ctx, 4, 30, m_.quantisation.rot_bits); !r) return r;
    if (auto r = integer(**t, "pos_bits", ctx, 4, 30, m_.quantisation.pos_bits); !r) return r;
    return integer(**t, "fragment_frames", ctx, 1, 65535, m_.quantisation.fragment_frames);
  }

  Manifest& m_;
};

}  // namespace

Result<Manifest> parse_manifest(std::string_view text, const std::filesystem::path& path) {
  Manifest m;
  m.path = path;
  m.dir = path.parent_path();
  toml::table root;
  try {
    root = toml::parse(text, path.string());
  } catch (const toml::parse_error& e) {
    return fail(ErrorCode::syntax, m.where(line_of(e.source())), std::string(e.description()));
  } catch (const std::exception& e) {
    return fail(ErrorCode::syntax, path.string(), e.what());
  }
  ManifestParser parser(m);
  if (auto r = parser.run(root); !r) return std::unexpected(r.error());
  return m;
}

Result<Manifest> load_manifest(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::io, path.string(), "cannot open the manifest for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return fail(ErrorCode::io, path.string(), "cannot read the manifest");
  return parse_manifest(ss.str(), path);
}

}  // namespace signcom::corpus
