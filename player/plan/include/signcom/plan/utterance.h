#pragma once
// What the planner is asked to say: signs with per-sign modifiers, grouped in clauses. The story
// syntax of docs/corpus.md ("Story syntax") parses into it (parse_utterance); the socket's structured
// `say` form (docs/protocol.md) maps onto the same struct field by field.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "signcom/core/error.h"

namespace signcom::plan {

// Story-syntax speed factors of `fast` and `slow`: the sample corpus records a fast stroke in 0.72
// and a slow one in 1.35 of the nominal time (docs/corpus.md), so playback runs 1/0.72 and 1/1.35.
inline constexpr double kFastSpeed = 1.0 / 0.72;
inline constexpr double kSlowSpeed = 1.0 / 1.35;

// How large the sign is wanted (story `big` / `small`). Recorded motion is not rescaled in space:
// the planner prefers instances whose `face` field names the size, and plays `big` 15 % slower and
// `small` 10 % faster (docs/planner.md).
enum class SignSize : std::uint8_t { normal, big, small };

struct SignRequest {
  std::string gloss;         // the gloss ("AMI"), or for a spelled word the word itself ("PARIS")
  bool spell = false;        // `#WORD`: spell the word from the letter signs, one letter per sign
  bool reverse = false;      // play the recorded sign backwards (AIMER(reverse) = AIMER-PAS)
  double speed = 1.0;        // playback speed factor, > 0
  std::uint32_t repeat = 1;  // times played, >= 1
  SignSize size = SignSize::normal;
  // Spatial inflection: the right wrist is brought to this point of signing space by two-bone IK
  // (model space, the skeleton's units: cm, x toward the signer's left, y up, z forward).
  std::optional<glm::vec3> location;
  double pause_after = 0.0;  // seconds of stillness after the sign (clause ends, `:`)
  std::string where;         // "name:line:col" of the token, for errors ("" for structured input)
};

enum class ClauseKind : std::uint8_t {
  statement,    // ended by `.` or by the end of the line
  exclamation,  // `!`
  question,     // `?`: raised brows and a forward lean over the whole clause
};

// Signs [first, first + count) of the utterance.
struct Clause {
  std::uint32_t first = 0;
  std::uint32_t count = 0;
  ClauseKind kind = ClauseKind::statement;
};

struct Utterance {
  std::vector<SignRequest> signs;
  std::vector<Clause> clauses;  // cover the signs in order, none empty
};

// Pauses the parser writes into SignRequest::pause_after.
inline constexpr double kClausePause = 0.2;  // after `.`, `!`, `?`
inline constexpr double kRolePause = 0.3;    // `:` (role shift)
inline constexpr double kLinePause = 0.5;    // between lines of a story

// Parses the story syntax: one utterance per line, lines joined with kLinePause; `GLOSS`,
// `GLOSS(m1,m2,...)` with modifiers reverse, fast, slow, big, small and the planner's extensions
// speed=X, repeat=N, at=LOCUS (a name of locus_position()) or at=x;y;z (cm); `#WORD`; `.` `!` `?` `:`;
// lines starting with `# ` are comments. Errors (syntax or bad_value, where = "name:line:col"): a
// token that is neither, an unknown modifier, a value out of range, an utterance with no sign.
Result<Utterance> parse_utterance(std::string_view text, std::string_view name = "say");

// Named loci of signing space (cm, model space as SignRequest::location): "left", "right",
// "centre" (or "center"), "up", "down", "far", "near"; nullopt for an unknown name.
std::optional<glm::vec3> locus_position(std::string_view name);

}  // namespace signcom::plan
