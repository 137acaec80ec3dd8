// The story syntax (docs/corpus.md, "Story syntax") and the planner's modifier extensions.

#include "signcom/plan/utterance.h"

#include <array>
#include <charconv>
#include <cmath>
#include <utility>

namespace signcom::plan {
namespace {

bool is_gloss_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
}
bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

std::string where_of(std::string_view name, std::size_t line, std::size_t col) {
  return std::string(name) + ":" + std::to_string(line) + ":" + std::to_string(col);
}

std::optional<double> to_number(std::string_view s) {
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// Applies one modifier ("fast", "speed=1.5", ...) to `sign`; an error message when it is not one.
std::optional<std::string> apply_modifier(std::string_view m, SignRequest& sign) {
  if (m == "reverse")
    sign.reverse = true;
  else if (m == "fast")
    sign.speed *= kFastSpeed;
  else if (m == "slow")
    sign.speed *= kSlowSpeed;
  else if (m == "big")
    sign.size = SignSize::big;
  else if (m == "small")
    sign.size = SignSize::small;
  else if (m.starts_with("speed=")) {
    const auto v = to_number(m.substr(6));
    if (!v || *v < 0.1 || *v > 10.0)
      return "found '" + std::string(m) + "', expected speed=X with X in [0.1, 10]";
    sign.speed *= *v;
  } else if (m.starts_with("repeat=")) {
    const auto v = to_number(m.substr(7));
    if (!v || *v < 1.0 || *v > 16.0 || std::floor(*v) != *v)
      return "found '" + std::string(m) + "', expected repeat=N with N an integer in [1, 16]";
    sign.repeat = static_cast<std::uint32_t>(*v);
  } else if (m.starts_with("at=")) {
    const std::string_view arg = m.substr(3);
    if (auto p = locus_position(arg)) {
      sign.location = *p;
      return std::nullopt;
    }
    std::array<float, 3> xyz{};
    std::size_t start = 0;
    for (int k = 0; k < 3; ++k) {
      const std::size_t semi = k < 2 ? arg.find(';', start) : arg.size();
      const auto v =
          semi == std::string_view::npos ? std::nullopt : to_number(arg.substr(start, semi - start));
      if (!v || std::fabs(*v) > 1000.0)
        return "found '" + std::string(m) +
               "', expected at=LOCUS (left, right, centre, up, down, far, near) or at=x;y;z in cm";
      xyz[static_cast<std::size_t>(k)] = static_cast<float>(*v);
      start = semi + 1;
    }
    sign.location = glm::vec3(xyz[0], xyz[1], xyz[2]);
  } else {
    return "found modifier '" + std::string(m) +
           "', expected reverse, fast, slow, big, small, speed=X, repeat=N or at=LOCUS";
  }
  return std::nullopt;
}

// Closes the open clause (signs since `open_first`) with `kind`; nothing when it is empty.
void close_clause(Utterance& u, std::uint32_t& open_first, ClauseKind kind, double pause) {
  const auto n = static_cast<std::uint32_t>(u.signs.size());
  if (n == open_first) return;
  u.clauses.push_back({open_first, n - open_first, kind});
  u.signs.back().pause_after += pause;
  open_first = n;
}

}  // namespace

std::optional<glm::vec3> locus_position(std::string_view name) {
  struct Locus {
    std::string_view name;
    glm::vec3 p;
  };
  // Right-hand targets in front of the signer (docs/corpus.md body frame; cm).
  static constexpr std::array<Locus, 8> kLoci{{{"centre", {-8.0f, 120.0f, 36.0f}},
                                               {"center", {-8.0f, 120.0f, 36.0f}},
                                               {"right", {-30.0f, 120.0f, 30.0f}},
                                               {"left", {16.0f, 120.0f, 32.0f}},
                                               {"up", {-10.0f, 142.0f, 32.0f}},
                                               {"down", {-10.0f, 104.0f, 30.0f}},
                                               {"far", {-10.0f, 122.0f, 46.0f}},
                                               {"near", {-8.0f, 120.0f, 22.0f}}}};
  for (const Locus& l : kLoci)
    if (l.name == name) return l.p;
  return std::nullopt;
}

Result<Utterance> parse_utterance(std::string_view text, std::string_view name) {
  Utterance u;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    std::size_t i = 0;
    while (i < line.size() && is_blank(line[i])) ++i;
    if (i == line.size() || (line[i] == '#' && (i + 1 == line.size() || is_blank(line[i + 1])))) continue;
    if (!u.signs.empty()) u.signs.back().pause_after += kLinePause;
    auto open_first = static_cast<std::uint32_t>(u.signs.size());
    while (i < line.size()) {
      if (is_blank(line[i])) {
        ++i;
        continue;
      }
      const std::size_t col = i + 1;
      const char c = line[i];
      if (c == '.' || c == '!' || c == '?' || c == ':') {
        if (u.signs.size() == open_first && c != ':' && u.clauses.empty() && open_first == 0)
          return fail(ErrorCode::syntax, where_of(name, line_no, col),
                      std::string("found '") + c + "' before any sign, expected a gloss");
        if (c == ':') {
          if (!u.signs.empty()) u.signs.back().pause_after += kRolePause;
        } else {
          close_clause(u, open_first,
                       c == '?'   ? ClauseKind::question
                       : c == '!' ? ClauseKind::exclamation
                                  : ClauseKind::statement,
                       kClausePause);
        }
        ++i;
        continue;
      }
      SignRequest sign;
      sign.where = where_of(name, line_no, col);
      if (c == '#') {
        sign.spell = true;
        ++i;
      }
      const std::size_t g0 = i;
      while (i < line.size() && is_gloss_char(line[i])) ++i;
      if (i == g0)
        return fail(ErrorCode::syntax, sign.where,
                    std::string("found '") + line[g0 < line.size() ? g0 : line.size() - 1] +
                        "', expected a gloss (A-Z, 0-9, '-', '_'), '#WORD' or one of . ! ? :");
      sign.gloss = std::string(line.substr(g0, i - g0));
      if (i < line.size() && line[i] == '(') {
        const std::size_t close = line.find(')', i);
        if (close == std::string_view::npos)
          return fail(ErrorCode::syntax, where_of(name, line_no, i + 1),
                      "found '(' without ')', expected GLOSS(m1,m2)");
        std::size_t m0 = i + 1;
        while (m0 <= close) {
          std::size_t comma = line.find(',', m0);
          if (comma == std::string_view::npos || comma > close) comma = close;
          const std::string_view mod = line.substr(m0, comma - m0);
          if (auto err = apply_modifier(mod, sign))
            return fail(ErrorCode::bad_value, where_of(name, line_no, m0 + 1), *err);
          m0 = comma + 1;
        }
        i = close + 1;
      }
      if (i < line.size() && !is_blank(line[i]) && line[i] != '.' && line[i] != '!' && line[i] != '?' &&
          line[i] != ':')
        return fail(
            ErrorCode::syntax, where_of(name, line_no, i + 1),
            std::string("found '") + line[i] + "' after gloss '" + sign.gloss + "', expected a blank");
      u.signs.push_back(std::move(sign));
    }
    close_clause(u, open_first, ClauseKind::statement, 0.0);
  }
  if (u.signs.empty())
    return fail(ErrorCode::syntax, where_of(name, 1, 1), "found no sign, expected at least one gloss");
  return u;
}

}  // namespace signcom::plan
