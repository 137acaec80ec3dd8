// [[lexicon]] folders: sign.mt's index.csv, one solved take per row (docs/manifest.md).
#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

#include "corpus_detail.h"
#include "signcom/core/strfmt.h"
#include "signcom/corpus/corpus.h"
#include "signcom/synth/face_rig.h"

namespace signcom::corpus {

std::vector<posesolve::FaceNeutral> pose_face_neutral() {
  std::vector<posesolve::FaceNeutral> out;
  for (const synth::FaceMarkerSite& s : synth::face_marker_sites())
    out.push_back({std::string(s.name), s.neutral});
  return out;
}

namespace detail {
namespace {

// One CSV record (RFC 4180: fields separated by commas, optionally in double quotes, "" inside
// quotes for a quote). Returns false on an unterminated quote.
bool split_csv(std::string_view line, std::vector<std::string>& out) {
  out.clear();
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur.push_back('"');
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur.push_back(c);
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(std::move(cur));
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(std::move(cur));
  return !quoted;
}

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return std::string(s);
}

}  // namespace

Result<std::vector<LexiconRow>> read_lexicon_index(const LexiconSpec& spec) {
  const std::filesystem::path csv = spec.dir / "index.csv";
  std::ifstream in(csv, std::ios::binary);
  if (!in) return fail(ErrorCode::io, csv.string(), "cannot open the lexicon's index.csv for reading");
  std::string line;
  std::vector<std::string> f;
  constexpr std::string_view kColumns[] = {"path", "spoken_language", "signed_language", "start",
                                           "end",  "words",           "glosses",         "priority"};
  if (!std::getline(in, line) || !split_csv(line, f))
    return fail(ErrorCode::syntax, csv.string() + ":1", "no header line, expected path,spoken_language,...");
  int col[8];
  for (int c = 0; c < 8; ++c) {
    col[c] = -1;
    for (std::size_t i = 0; i < f.size(); ++i)
      if (trim(f[i]) == kColumns[c]) col[c] = static_cast<int>(i);
    if (col[c] < 0 && c != 1 && c != 7)
      return fail(ErrorCode::syntax, csv.string() + ":1",
                  strfmt("no column '{}', expected the header path,spoken_language,signed_language,start,end,"
                         "words,glosses,priority",
                         kColumns[c]));
  }
  std::vector<LexiconRow> rows;
  for (std::uint32_t n = 2; std::getline(in, line); ++n) {
    if (trim(line).empty()) continue;
    const std::string where = strfmt("{}:{}", csv.string(), n);
    if (!split_csv(line, f)) return fail(ErrorCode::syntax, where, "a quoted field is not closed");
    auto field = [&](int c) {
      return col[c] >= 0 && static_cast<std::size_t>(col[c]) < f.size()
                 ? trim(f[static_cast<std::size_t>(col[c])])
                 : std::string();
    };
    LexiconRow r;
    r.where = where;
    r.path = spec.dir / field(0);
    r.signed_language = field(2);
    r.words = field(5);
    r.gloss = field(6);
    for (int c : {3, 4}) {
      const std::string v = field(c);
      double ms = 0.0;
      const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), ms);
      if (ec != std::errc() || p != v.data() + v.size() || ms < 0.0)
        return fail(ErrorCode::bad_value, where,
                    strfmt("column '{}' holds '{}', expected milliseconds >= 0", kColumns[c], v));
      (c == 3 ? r.start_ms : r.end_ms) = ms;
    }
    if (field(0).empty()) return fail(ErrorCode::bad_value, where, "empty 'path', expected a .pose file");
    if (r.gloss.empty())
      return fail(ErrorCode::bad_value, where, "empty 'glosses', expected the sign's gloss");
    if (!spec.signed_language.empty() && r.signed_language != spec.signed_language) continue;
    if (std::find(spec.exclude.begin(), spec.exclude.end(), r.gloss) != spec.exclude.end()) continue;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(r.path, ec))
      return fail(ErrorCode::not_found, where, "no file '" + r.path.string() + "' (column 'path')");
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace detail
}  // namespace signcom::corpus
