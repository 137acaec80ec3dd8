// Face training data from a corpus: weights CSV and markers on its frames (face_data.h).

#include "signcom/facetrain/face_data.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace signcom::facetrain {
namespace {

std::string loc(std::string_view source, std::size_t line, std::size_t col) {
  return std::string(source) + ":" + std::to_string(line) + ":" + std::to_string(col);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Splits one line at commas; each field with its 1-based column.
void split(std::string_view line, std::vector<std::pair<std::string_view, std::size_t>>& out) {
  out.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    const std::string_view f =
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    out.emplace_back(trim(f), start + 1);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

}  // namespace

Result<WeightTable> parse_weights_csv(std::string_view text, std::string_view source) {
  WeightTable t;
  std::vector<std::pair<std::string_view, std::size_t>> fields;
  std::size_t line_no = 0, pos = 0;
  int frame_col = -1;
  std::vector<int> name_col;  // field index -> name index or -1
  bool header = true;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    if (trim(line).empty()) continue;
    split(line, fields);
    if (header) {
      header = false;
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::string_view f = fields[i].first;
        if (f.empty())
          return fail(ErrorCode::syntax, loc(source, line_no, fields[i].second), "empty column name");
        if (f == "frame") {
          frame_col = static_cast<int>(i);
          name_col.push_back(-1);
        } else if (f == "time") {
          name_col.push_back(-1);
        } else {
          if (std::find(t.names.begin(), t.names.end(), f) != t.names.end())
            return fail(ErrorCode::bad_value, loc(source, line_no, fields[i].second),
                        "column '" + std::string(f) + "' appears twice");
          name_col.push_back(static_cast<int>(t.names.size()));
          t.names.emplace_back(f);
        }
      }
      if (t.names.empty())
        return fail(ErrorCode::syntax, loc(source, line_no, 1),
                    "no blendshape columns; expected frame,time,<names>");
      continue;
    }
    if (fields.size() != name_col.size())
      return fail(ErrorCode::syntax, loc(source, line_no, 1),
                  std::to_string(fields.size()) + " fields; expected " + std::to_string(name_col.size()) +
                      " as in the header");
    const std::size_t row = t.frames.size();
    t.weights.resize((row + 1) * t.names.size());
    std::uint32_t frame = static_cast<std::uint32_t>(row);
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::string_view f = fields[i].first;
      const std::string where = loc(source, line_no, fields[i].second);
      if (static_cast<int>(i) == frame_col) {
        const auto r = std::from_chars(f.data(), f.data() + f.size(), frame);
        if (r.ec != std::errc() || r.ptr != f.data() + f.size())
          return fail(ErrorCode::syntax, where,
                      "frame '" + std::string(f) + "'; expected a non-negative integer");
        continue;
      }
      double v = 0.0;
      const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (r.ec != std::errc() || r.ptr != f.data() + f.size() || !std::isfinite(v))
        return fail(ErrorCode::syntax, where, "'" + std::string(f) + "'; expected a number");
      if (name_col[i] >= 0)
        t.weights[row * t.names.size() + static_cast<std::size_t>(name_col[i])] = static_cast<float>(v);
    }
    t.frames.push_back(frame);
  }
  if (header)
    return fail(ErrorCode::syntax, loc(source, 1, 1), "empty file; expected a header frame,time,<names>");
  return t;
}

namespace {

// The packed takes, then those that only train the face model ([[take]] pack = false).
std::vector<const corpus::Take*> all_takes(const corpus::Corpus& corpus) {
  std::vector<const corpus::Take*> out;
  for (const corpus::Take& t : corpus.takes) out.push_back(&t);
  for (const corpus::Take& t : corpus.training_takes) out.push_back(&t);
  return out;
}

}  // namespace

bool has_face_training_data(const corpus::Corpus& corpus) {
  for (const corpus::Take* t : all_takes(corpus))
    if (t->markers && !t->face_markers.empty() && !t->face_weights.empty()) return true;
  return false;
}

Result<FaceDataset> load_face_dataset(const corpus::Corpus& corpus, std::string_view training_take) {
  const std::vector<const corpus::Take*> takes = all_takes(corpus);
  std::vector<std::size_t> usable;
  for (std::size_t i = 0; i < takes.size(); ++i) {
    const corpus::Take& t = *takes[i];
    if (t.markers && !t.face_markers.empty() && !t.face_weights.empty()) usable.push_back(i);
  }
  if (usable.empty())
    return fail(ErrorCode::not_found, corpus.manifest.path.string(),
                "no take has both face markers and face_weights");
  std::size_t train = usable.front();
  const std::string_view wanted = training_take.empty() ? std::string_view("face_training") : training_take;
  bool found = false;
  for (std::size_t i : usable)
    if (takes[i]->name == wanted) train = i, found = true;
  if (!found && !training_take.empty())
    return fail(ErrorCode::not_found, corpus.manifest.path.string(),
                "training take '" + std::string(training_take) + "' has no face markers and weights");

  FaceDataset ds;
  const corpus::Take& tt = *takes[train];
  for (std::uint32_t m : tt.face_markers) ds.marker_names.push_back(tt.markers->labels[m]);
  const auto ref =
      std::find(ds.marker_names.begin(), ds.marker_names.end(), corpus.manifest.reference_marker);
  if (ref == ds.marker_names.end())
    return fail(ErrorCode::not_found, corpus.manifest.path.string(),
                "reference marker '" + corpus.manifest.reference_marker +
                    "' is not among the face markers of take '" + tt.name + "'");
  ds.reference_marker = static_cast<std::uint32_t>(ref - ds.marker_names.begin());

  // The training take first, so that its CSV fixes the blendshape names.
  std::vector<std::size_t> order{train};
  for (std::size_t i : usable)
    if (i != train) order.push_back(i);
  for (std::size_t ti : order) {
    const corpus::Take& take = *takes[ti];
    std::ifstream in(take.face_weights, std::ios::binary);
    if (!in) return fail(ErrorCode::io, take.face_weights.string(), "cannot read the face weights CSV");
    std::stringstream ss;
    ss << in.rdbuf();
    auto table = parse_weights_csv(ss.str(), take.face_weights.string());
    if (!table) return std::unexpected(table.error());
    if (ds.blendshape_names.empty()) ds.blendshape_names = table->names;
    std::vector<int> col(ds.blendshape_names.size(), -1);
    for (std::size_t b = 0; b < col.size(); ++b) {
      const auto it = std::find(table->names.begin(), table->names.end(), ds.blendshape_names[b]);
      if (it == table->names.end())
        return fail(ErrorCode::mismatch, take.face_weights.string(),
                    "blendshape '" + ds.blendshape_names[b] + "' of the training take is missing");
      col[b] = static_cast<int>(it - table->names.begin());
    }
    // Marker columns of this take in dataset order.
    const MarkerSet& ms = *take.markers;
    std::vector<int> mcol(ds.marker_names.size(), -1);
    for (std::size_t m = 0; m < mcol.size(); ++m)
      for (std::uint32_t fm : take.face_markers)
        if (ms.labels[fm] == ds.marker_names[m]) mcol[m] = static_cast<int>(fm);
    FaceTake ft;
    ft.name = take.name;
    ft.frames = static_cast<std::uint32_t>(table->frames.size());
    const std::size_t n = ds.marker_names.size(), k = ds.blendshape_names.size(), nl = ms.labels.size();
    ft.markers.assign(std::size_t{ft.frames} * n, glm::vec3(0.0f));
    ft.valid.assign(std::size_t{ft.frames} * n, 0);
    ft.weights.resize(std::size_t{ft.frames} * k);
    for (std::uint32_t r = 0; r < ft.frames; ++r) {
      for (std::size_t b = 0; b < k; ++b)
        ft.weights[r * k + b] = table->weights[r * table->names.size() + static_cast<std::size_t>(col[b])];
      const double c =
          (static_cast<double>(table->frames[r]) - take.marker_first_frame) / take.marker_frame_step;
      if (!(c >= 0.0) || c > static_cast<double>(ms.frame_count) - 1.0) continue;
      const auto c0 = static_cast<std::uint32_t>(std::floor(c));
      const std::uint32_t c1 = std::min(c0 + 1, ms.frame_count - 1);
      const auto u = static_cast<float>(c - c0);
      for (std::size_t m = 0; m < n; ++m) {
        if (mcol[m] < 0) continue;
        const std::size_t i0 = std::size_t{c0} * nl + static_cast<std::size_t>(mcol[m]);
        const std::size_t i1 = std::size_t{c1} * nl + static_cast<std::size_t>(mcol[m]);
        const bool v0 = ms.valid[i0] != 0, v1 = ms.valid[i1] != 0 || u < 1e-6f;
        if (!v0 || !v1) continue;
        ft.markers[r * n + m] =
            u < 1e-6f ? ms.positions[i0] : ms.positions[i0] * (1.0f - u) + ms.positions[i1] * u;
        ft.valid[r * n + m] = 1;
      }
    }
    ds.takes.push_back(std::move(ft));
  }
  ds.training_take = 0;
  return ds;
}

}  // namespace signcom::facetrain
