#pragma once
// Private to signcom::corpus: reading a [[lexicon]]'s index.csv.

#include <filesystem>
#include <string>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/corpus/manifest.h"

namespace signcom::corpus::detail {

struct LexiconRow {
  std::string where;  // "<dir>/index.csv:LINE"
  std::filesystem::path path;
  std::string signed_language, words, gloss;
  double start_ms = 0.0, end_ms = 0.0;  // 0, 0: the whole file
};

// The rows of spec.dir/index.csv that pass the language filter and the exclude list. Errors name
// "index.csv:LINE": a missing column, a bad number, an empty path or gloss, a missing file.
Result<std::vector<LexiconRow>> read_lexicon_index(const LexiconSpec& spec);

}  // namespace signcom::corpus::detail
