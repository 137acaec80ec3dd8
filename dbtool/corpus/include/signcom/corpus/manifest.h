#pragma once
// corpus.toml: which files make the corpus, how joints map to body parts, which EAF tiers carry
// glosses for which channel, and the packer's quantisation defaults. docs/manifest.md describes
// every key. Parsing is strict: unknown keys, wrong types and out-of-range values are errors whose
// `where` is "<manifest path>:line:column" and whose message names the key, what was found and
// what was expected.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/body_part.h"
#include "signcom/core/error.h"

namespace signcom::corpus {

// Where a manifest value came from, for errors found after parsing (a missing file, an unmatched
// joint): "corpus.toml:12:1".
struct SourceLine {
  std::uint32_t line = 0;
  std::uint32_t column = 0;
};

// One [[take]]: a BVH recording (or a pose-format file of keypoints, solved onto the corpus
// skeleton) with its annotations and optional face markers.
struct TakeSpec {
  std::string name;            // unique among takes
  std::filesystem::path bvh;   // resolved against the manifest's folder; empty for a pose take
  std::filesystem::path pose;  // a .pose file in place of `bvh` (docs/pose-import.md)
  std::filesystem::path c3d;   // empty when the take has no face markers
  std::filesystem::path eaf;
  std::filesystem::path face_weights;  // CSV of blendshape weights; empty when none (face issue)
  double c3d_offset = 0.0;             // seconds: BVH time of the C3D's first stored frame
  double eaf_offset = 0.0;             // seconds: BVH time of the EAF's time 0
  // `glosses = [...]`: only these glosses of the take are packed, each annotation cut out as a
  // sequence of its own ("take01/N"); the rest of the take is left out. Empty: the whole take.
  std::vector<std::string> glosses;
  SourceLine glosses_at;
  // `pack = false`: the take only trains the face model (it needs c3d and face_weights); it is not
  // packed and not indexed (Corpus::training_takes).
  bool pack = true;
  SourceLine at;
};

// One pattern of [[parts]]: joints (or, for Face, marker labels) whose name matches `pattern` get
// `part`. Patterns are tried in manifest order; the first match wins.
struct PartRule {
  std::string pattern;  // '*' any run of characters, '?' one character; case-sensitive
  BodyPart part = BodyPart::LowerBody;
  SourceLine at;
};

// One [[tiers.gloss]]: an EAF tier whose annotations are glosses signed on `parts`.
struct GlossTierSpec {
  std::string tier;
  PartMask parts = 0;
  SourceLine at;
};

// One [[tiers.field]]: an EAF tier whose annotation values become the field `field` of the gloss
// annotations they belong to (docs/manifest.md: the annotation they depend on, else those they
// overlap on `gloss_tier`, or on every gloss tier when `gloss_tier` is empty).
struct FieldTierSpec {
  std::string tier;
  std::string field;       // "phonetic", "grammatical", ...
  std::string gloss_tier;  // optional restriction to one gloss tier
  SourceLine at;
};

// One [[lexicon]]: a folder of pose-format signs listed by an index.csv in sign.mt's layout
// (path, spoken_language, signed_language, start, end, words, glosses, priority); each row is one
// sign, one take with one index entry (docs/manifest.md).
struct LexiconSpec {
  std::filesystem::path dir;         // resolved against the manifest's folder
  std::string signed_language;       // only rows of this language; empty: every row
  PartMask parts = kAllPartsMask;    // the parts each sign is indexed on
  std::vector<std::string> exclude;  // glosses skipped (a letter another sign language forms otherwise)
  SourceLine at;
};

struct Quantisation {
  int rot_bits = 15;          // 4..30
  int pos_bits = 16;          // 4..30
  int fragment_frames = 128;  // 1..65535
};

struct Manifest {
  std::filesystem::path path;  // the manifest file as given
  std::filesystem::path dir;   // its folder: relative paths resolve against it
  std::string name;
  std::string unit = "cm";         // "mm" | "cm" | "m": the BVH's length unit
  double rate = 100.0;             // BVH frames per second that every take must have
  std::filesystem::path skeleton;  // [corpus] skeleton: the BVH whose hierarchy every take has; empty:
                                   // the first BVH take's
  std::vector<TakeSpec> takes;
  std::vector<LexiconSpec> lexicons;
  std::vector<PartRule> joint_rules;   // [[parts]] entries for skeleton parts
  std::vector<PartRule> marker_rules;  // [[parts]] entries with part = "Face"
  std::string reference_marker = "UpperNose";
  std::vector<GlossTierSpec> gloss_tiers;
  std::vector<FieldTierSpec> field_tiers;
  Quantisation quantisation;

  // "<path>:line:col" for a value of this manifest.
  std::string where(SourceLine at) const;
};

// Parses manifest text; `path` names it in errors and gives the folder paths resolve against.
Result<Manifest> parse_manifest(std::string_view text, const std::filesystem::path& path);
// Reads and parses a file (io error when it cannot be read).
Result<Manifest> load_manifest(const std::filesystem::path& path);

// True when `name` matches the glob `pattern` ('*' any run, '?' one character, case-sensitive).
bool glob_match(std::string_view pattern, std::string_view name);

}  // namespace signcom::corpus
