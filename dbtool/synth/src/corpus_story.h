#pragma once
// The story syntax (docs/corpus.md): one utterance per line, glosses separated by blanks, per-sign
// modifiers in parentheses "AIMER(reverse)", "GRAND(big,slow)", fingerspelling "#ZOE", punctuation
// tokens "." (end of clause), "?" (question: raised brows over the clause), ":" (pause, role shift),
// "!" (emphasis). A line starting with "# " (hash, blank) or a lone "#" is a comment.

#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::synth {

struct StoryToken {
  std::string gloss;                   // a gloss, or one letter for fingerspelling
  std::vector<std::string> modifiers;  // reverse | fast | slow | big | small
  bool letter = false;                 // from a "#WORD" token
  int clause = 0;                      // clause number within the utterance
  bool question = false;               // the clause ends with '?'
  bool pause_after = false;            // ':' or a clause end follows
};

struct StoryUtterance {
  std::string text;  // the line as written (the sign's context)
  std::vector<StoryToken> tokens;
};

// Parses one utterance; `where` names it in errors.
Result<StoryUtterance> parse_utterance(std::string_view line, std::string_view where);

// Parses a story file's text: comments and blank lines are skipped.
Result<std::vector<StoryUtterance>> parse_story(std::string_view text, std::string_view source);

}  // namespace signcom::synth
