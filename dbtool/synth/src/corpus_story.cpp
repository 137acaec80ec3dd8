// Story syntax parser (see corpus_story.h).

#include "corpus_story.h"

#include <cctype>

namespace signcom::synth {

Result<StoryUtterance> parse_utterance(std::string_view line, std::string_view where) {
  StoryUtterance u;
  u.text = std::string(line);
  int clause = 0;
  std::size_t clause_begin = 0;
  std::size_t pos = 0;
  auto close_clause = [&](bool question) {
    for (std::size_t i = clause_begin; i < u.tokens.size(); ++i) u.tokens[i].question = question;
    if (!u.tokens.empty()) u.tokens.back().pause_after = true;
    clause_begin = u.tokens.size();
    ++clause;
  };
  while (pos < line.size()) {
    while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t' || line[pos] == '\r')) ++pos;
    if (pos >= line.size()) break;
    std::size_t end = pos;
    int depth = 0;
    while (end < line.size() && (depth > 0 || (line[end] != ' ' && line[end] != '\t' && line[end] != '\r'))) {
      if (line[end] == '(') ++depth;
      if (line[end] == ')') --depth;
      ++end;
    }
    const std::string_view tok = line.substr(pos, end - pos);
    const std::string at = std::string(where) + ":" + std::to_string(pos + 1);
    pos = end;
    if (tok == "." || tok == "!") {
      close_clause(false);
      continue;
    }
    if (tok == "?") {
      close_clause(true);
      continue;
    }
    if (tok == ":") {
      if (!u.tokens.empty()) u.tokens.back().pause_after = true;
      continue;
    }
    if (tok.starts_with('#')) {
      if (tok.size() < 2)
        return fail(ErrorCode::syntax, at, "'#' must be followed by letters to fingerspell");
      for (char c : tok.substr(1)) {
        if (c < 'A' || c > 'Z')
          return fail(ErrorCode::syntax, at,
                      "fingerspelling: expected letters A-Z, found '" + std::string(1, c) + "'");
        u.tokens.push_back({std::string(1, c), {}, true, clause, false, false});
      }
      continue;
    }
    StoryToken t;
    t.clause = clause;
    const std::size_t open = tok.find('(');
    t.gloss = std::string(tok.substr(0, open));
    if (t.gloss.empty()) return fail(ErrorCode::syntax, at, "expected a gloss before '('");
    for (char c : t.gloss)
      if (!(std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) ||
            c == '-' || c == '_'))
        return fail(ErrorCode::syntax, at,
                    "gloss '" + t.gloss + "': expected upper-case letters, digits, '-' or '_'");
    if (open != std::string_view::npos) {
      if (!tok.ends_with(')'))
        return fail(ErrorCode::syntax, at,
                    "modifiers: expected ')' at the end of '" + std::string(tok) + "'");
      std::string_view mods = tok.substr(open + 1, tok.size() - open - 2);
      std::size_t mp = 0;
      while (mp <= mods.size()) {
        std::size_t comma = mods.find(',', mp);
        if (comma == std::string_view::npos) comma = mods.size();
        const std::string m(mods.substr(mp, comma - mp));
        if (m != "reverse" && m != "fast" && m != "slow" && m != "big" && m != "small")
          return fail(ErrorCode::syntax, at, "modifier '" + m + "', expected reverse|fast|slow|big|small");
        t.modifiers.push_back(m);
        mp = comma + 1;
      }
    }
    u.tokens.push_back(std::move(t));
  }
  if (clause_begin < u.tokens.size()) close_clause(false);
  if (u.tokens.empty()) return fail(ErrorCode::syntax, std::string(where), "utterance without signs");
  return u;
}

Result<std::vector<StoryUtterance>> parse_story(std::string_view text, std::string_view source) {
  std::vector<StoryUtterance> out;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) continue;
    if (line[first] == '#' && (first + 1 >= line.size() || line[first + 1] == ' ')) continue;  // "# comment"
    auto u = parse_utterance(line, std::string(source) + ":" + std::to_string(line_no));
    if (!u) return std::unexpected(u.error());
    out.push_back(std::move(*u));
  }
  return out;
}

}  // namespace signcom::synth
