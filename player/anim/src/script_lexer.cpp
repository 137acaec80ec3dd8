#include "script_lexer.h"

namespace signcom::anim::script {
namespace {

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}
bool is_punct(char c) {
  return c == '=' || c == ',' || c == '(' || c == ')' || c == '{' || c == '}' || c == '#' || c == ':';
}

}  // namespace

std::vector<Token> lex(std::string_view text) {
  std::vector<Token> out;
  std::uint32_t line = 1, col = 1;
  std::size_t i = 0;
  auto advance = [&](std::size_t n) {
    i += n;
    col += static_cast<std::uint32_t>(n);
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      out.push_back({Tok::newline, text.substr(i, 1), line, col});
      ++i;
      ++line;
      col = 1;
      continue;
    }
    if (is_blank(c)) {
      advance(1);
      continue;
    }
    // A comment: '#' not glued to a word on its left (so that AMI#0 stays a reference).
    if (c == '#' && (out.empty() || out.back().kind != Tok::word || i == 0 || is_blank(text[i - 1]) ||
                     text[i - 1] == '\n')) {
      while (i < text.size() && text[i] != '\n') advance(1);
      continue;
    }
    if (is_punct(c)) {
      Tok k = Tok::equals;
      switch (c) {
        case '=':
          k = Tok::equals;
          break;
        case ',':
          k = Tok::comma;
          break;
        case '(':
          k = Tok::lparen;
          break;
        case ')':
          k = Tok::rparen;
          break;
        case '{':
          k = Tok::lbrace;
          break;
        case '}':
          k = Tok::rbrace;
          break;
        case '#':
          k = Tok::hash;
          break;
        default:
          k = Tok::colon;
          break;
      }
      out.push_back({k, text.substr(i, 1), line, col});
      advance(1);
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && text[j] != '\n' && !is_blank(text[j]) && !is_punct(text[j])) ++j;
    out.push_back({Tok::word, text.substr(i, j - i), line, col});
    advance(j - i);
  }
  out.push_back({Tok::end, {}, line, col});
  return out;
}

std::string_view describe(const Token& t) {
  switch (t.kind) {
    case Tok::newline:
      return "end of line";
    case Tok::end:
      return "end of input";
    default:
      return t.text;
  }
}

}  // namespace signcom::anim::script
