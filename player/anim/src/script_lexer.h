#pragma once
// Tokens of the scenario script (private to signcom::anim). Words are maximal runs of bytes that are
// neither blanks nor punctuation; numbers and glosses are words, interpreted by the parser.

#include <cstdint>
#include <string_view>
#include <vector>

namespace signcom::anim::script {

enum class Tok : std::uint8_t {
  word,
  equals,
  comma,
  lparen,
  rparen,
  lbrace,
  rbrace,
  hash,
  colon,
  newline,
  end
};

struct Token {
  Tok kind = Tok::end;
  std::string_view text;
  std::uint32_t line = 1;
  std::uint32_t column = 1;
};

// Splits `text` into tokens; comments (# at the start of a word position followed by a blank or at
// line start) are dropped. Never fails: every byte is part of a token or a blank.
std::vector<Token> lex(std::string_view text);

std::string_view describe(const Token& t);

}  // namespace signcom::anim::script
