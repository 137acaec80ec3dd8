// ELAN EAF reader (EAF 2.7 to 3.0) on pugixml. The document is read in passes: header and version, time
// slots, linguistic types and vocabularies (which follow the tiers in the file), tiers with their
// annotations, then slot times (see eaf_slots.cpp) and reference chains. Every error names the element
// by "<source>:<line>:<col>" of its start tag.

#include <algorithm>
#include <charconv>
#include <fstream>
#include <iterator>
#include <optional>
#include <pugixml.hpp>
#include <sstream>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "eaf_slots.h"
#include "signcom/import/eaf.h"

namespace signcom::import {

std::size_t EafFile::annotation_count() const {
  std::size_t n = 0;
  for (const auto& tier : tiers) n += tier.annotations.size();
  return n;
}

const EafTier* EafFile::find_tier(std::string_view id) const {
  for (const auto& tier : tiers) {
    if (tier.id == id) return &tier;
  }
  return nullptr;
}

namespace {

using eaf_detail::SlotSpan;
using eaf_detail::SlotTimes;

// Times beyond this (about 31 years) are refused, so that interpolation arithmetic cannot overflow.
constexpr std::int64_t kMaxTimeMs = 1'000'000'000'000;

// Where an annotation came from, kept beside it until times and references are resolved.
struct AnnotationSource {
  std::ptrdiff_t offset = 0;  // byte offset of its ALIGNABLE_ANNOTATION or REF_ANNOTATION tag
  SlotSpan slots;             // alignable annotations only
};

// Where an annotation is: tier index and index in that tier's (not yet sorted) annotations.
struct AnnotationPlace {
  std::size_t tier = 0;
  std::size_t index = 0;
};

class Reader {
 public:
  Reader(std::string_view xml, std::string_view source) : xml_(xml), source_(source) {}

  Result<EafFile> run();

 private:
  std::string where(std::ptrdiff_t offset) const;
  // The offset of an element's '<' (pugixml reports the name that follows it).
  std::ptrdiff_t tag_offset(pugi::xml_node node) const {
    const std::ptrdiff_t at = node.offset_debug();
    const bool after_lt = at > 0 && static_cast<std::size_t>(at) <= xml_.size() &&
                          xml_[static_cast<std::size_t>(at) - 1] == '<';
    return after_lt ? at - 1 : at;
  }
  std::unexpected<Error> fail_at(pugi::xml_node node, ErrorCode code, std::string message) const {
    return fail(code, where(tag_offset(node)), std::move(message));
  }
  // The attribute's value, or an error naming the element and the missing attribute.
  Result<std::string_view> required(pugi::xml_node node, const char* name) const;

  Result<pugi::xml_node> parse(pugi::xml_document& doc) const;
  Result<void> read_version(pugi::xml_node root);
  Result<void> read_header(pugi::xml_node root);
  Result<void> read_time_order(pugi::xml_node root);
  Result<void> read_linguistic_types(pugi::xml_node root);
  Result<void> read_constraints(pugi::xml_node root) const;
  Result<void> read_vocabularies(pugi::xml_node root);
  Result<void> read_tiers(pugi::xml_node root);
  Result<void> read_annotation(pugi::xml_node annotation, std::size_t tier_index);
  Result<std::vector<std::size_t>> tiers_parents_first() const;
  Result<void> time_alignable_annotations();
  Result<void> resolve_references();
  void sort_tiers();

  std::string_view xml_;
  std::string_view source_;
  EafFile file_;
  std::vector<std::optional<std::int64_t>> declared_;
  std::unordered_map<std::string, std::size_t> slot_index_;
  std::unordered_map<std::string, AnnotationPlace> annotation_index_;
  std::unordered_map<std::string, std::size_t> tier_index_;
  std::unordered_set<std::string> type_ids_;
  std::unordered_set<std::string> cv_ids_;
  std::vector<std::vector<AnnotationSource>> sources_;  // parallel to file_.tiers[t].annotations
  std::vector<std::ptrdiff_t> tier_offsets_;
  std::vector<std::ptrdiff_t> type_offsets_;  // parallel to file_.linguistic_types
};

std::string Reader::where(std::ptrdiff_t offset) const {
  std::size_t end = offset < 0 ? 0 : std::min(static_cast<std::size_t>(offset), xml_.size());
  std::size_t line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < end; ++i) {
    if (xml_[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return std::string(source_) + ":" + std::to_string(line) + ":" + std::to_string(end - line_start + 1);
}

Result<std::string_view> Reader::required(pugi::xml_node node, const char* name) const {
  const pugi::xml_attribute attr = node.attribute(name);
  if (!attr) {
    return fail_at(node, ErrorCode::syntax,
                   std::string(node.name()) + " has no " + name + " attribute; expected one");
  }
  return std::string_view(attr.value());
}

Result<pugi::xml_node> Reader::parse(pugi::xml_document& doc) const {
  const unsigned options = pugi::parse_default | pugi::parse_ws_pcdata_single;
  const pugi::xml_parse_result result =
      doc.load_buffer(xml_.data(), xml_.size(), options, pugi::encoding_utf8);
  if (!result) {
    // An error in the input's last, unfinished tag (no '>' follows it), or elements still open at the end,
    // means the input was cut short; anything else is a syntax error.
    const std::size_t at = result.offset < 0 ? 0 : static_cast<std::size_t>(result.offset);
    const bool cut = at >= xml_.size() || xml_.find('>', at) == std::string_view::npos;
    const ErrorCode code =
        (cut && result.status != pugi::status_no_document_element) ? ErrorCode::truncated : ErrorCode::syntax;
    return fail(code, where(result.offset),
                std::string("malformed XML: ") + result.description() + "; expected an EAF document");
  }
  const pugi::xml_node root = doc.document_element();
  if (std::string_view(root.name()) != "ANNOTATION_DOCUMENT") {
    return fail(ErrorCode::syntax, where(tag_offset(root)),
                "root element is '" + std::string(root.name()) + "'; expected ANNOTATION_DOCUMENT");
  }
  return root;
}

// Parses "major.minor" with both parts decimal.
std::optional<std::pair<int, int>> parse_version(std::string_view text) {
  const std::size_t dot = text.find('.');
  if (dot == std::string_view::npos) return std::nullopt;
  int major = 0;
  int minor = 0;
  const auto a = std::from_chars(text.data(), text.data() + dot, major);
  const auto b = std::from_chars(text.data() + dot + 1, text.data() + text.size(), minor);
  if (a.ec != std::errc{} || a.ptr != text.data() + dot || b.ec != std::errc{} ||
      b.ptr != text.data() + text.size() || dot == 0 || dot + 1 == text.size()) {
    return std::nullopt;
  }
  return std::pair{major, minor};
}

Result<void> Reader::read_version(pugi::xml_node root) {
  // EAF 2.8 and later name the format in FORMAT (VERSION repeats it); EAF 2.7 has VERSION only.
  pugi::xml_attribute attr = root.attribute("FORMAT");
  if (!attr) attr = root.attribute("VERSION");
  if (!attr) {
    return fail_at(root, ErrorCode::bad_version,
                   "ANNOTATION_DOCUMENT has neither FORMAT nor VERSION; expected EAF version 2.7 to 3.0");
  }
  file_.version = attr.value();
  const auto v = parse_version(file_.version);
  if (!v || *v < std::pair{2, 7} || *v > std::pair{3, 0}) {
    return fail_at(root, ErrorCode::bad_version,
                   std::string("ANNOTATION_DOCUMENT ") + attr.name() + " is '" + file_.version +
                       "'; this reader supports EAF 2.7 to 3.0");
  }
  return {};
}

Result<void> Reader::read_header(pugi::xml_node root) {
  const pugi::xml_node header = root.child("HEADER");
  if (!header) return fail_at(root, ErrorCode::syntax, "ANNOTATION_DOCUMENT has no HEADER; expected one");
  if (const pugi::xml_attribute units = header.attribute("TIME_UNITS")) {
    if (std::string_view(units.value()) != "milliseconds") {
      return fail_at(header, ErrorCode::unsupported,
                     "HEADER TIME_UNITS is '" + std::string(units.value()) + "'; expected milliseconds");
    }
  }
  for (const pugi::xml_node media : header.children("MEDIA_DESCRIPTOR")) {
    auto url = required(media, "MEDIA_URL");
    if (!url) return std::unexpected(url.error());
    file_.media_urls.emplace_back(*url);
  }
  return {};
}

Result<void> Reader::read_time_order(pugi::xml_node root) {
  const pugi::xml_node order = root.child("TIME_ORDER");
  if (!order) return fail_at(root, ErrorCode::syntax, "ANNOTATION_DOCUMENT has no TIME_ORDER; expected one");
  for (const pugi::xml_node slot : order.children("TIME_SLOT")) {
    auto id = required(slot, "TIME_SLOT_ID");
    if (!id) return std::unexpected(id.error());
    if (!slot_index_.try_emplace(std::string(*id), declared_.size()).second) {
      return fail_at(slot, ErrorCode::bad_value, "TIME_SLOT_ID '" + std::string(*id) + "' appears twice");
    }
    std::optional<std::int64_t> time;
    if (const pugi::xml_attribute value = slot.attribute("TIME_VALUE")) {
      const std::string_view text = value.value();
      std::int64_t t = 0;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), t);
      if (r.ec != std::errc{} || r.ptr != text.data() + text.size() || t < 0 || t > kMaxTimeMs) {
        return fail_at(slot, ErrorCode::bad_value,
                       "TIME_SLOT '" + std::string(*id) + "' TIME_VALUE is '" + std::string(text) +
                           "'; expected whole milliseconds from 0 to " + std::to_string(kMaxTimeMs));
      }
      time = t;
    }
    declared_.push_back(time);
  }
  return {};
}

std::optional<EafConstraint> parse_constraint(std::string_view text) {
  if (text == "Time_Subdivision") return EafConstraint::time_subdivision;
  if (text == "Symbolic_Subdivision") return EafConstraint::symbolic_subdivision;
  if (text == "Symbolic_Association") return EafConstraint::symbolic_association;
  if (text == "Included_In") return EafConstraint::included_in;
  return std::nullopt;
}

constexpr const char* kConstraintNames =
    "Time_Subdivision, Symbolic_Subdivision, Symbolic_Association or Included_In";

Result<void> Reader::read_linguistic_types(pugi::xml_node root) {
  for (const pugi::xml_node node : root.children("LINGUISTIC_TYPE")) {
    EafLinguisticType type;
    auto id = required(node, "LINGUISTIC_TYPE_ID");
    if (!id) return std::unexpected(id.error());
    type.id = *id;
    if (const pugi::xml_attribute c = node.attribute("CONSTRAINTS")) {
      auto constraint = parse_constraint(c.value());
      if (!constraint) {
        return fail_at(node, ErrorCode::bad_value,
                       "LINGUISTIC_TYPE '" + type.id + "' CONSTRAINTS is '" + c.value() + "'; expected " +
                           kConstraintNames);
      }
      type.constraint = *constraint;
    }
    if (const pugi::xml_attribute a = node.attribute("TIME_ALIGNABLE")) {
      const std::string_view text = a.value();
      if (text != "true" && text != "false") {
        return fail_at(node, ErrorCode::bad_value,
                       "LINGUISTIC_TYPE '" + type.id + "' TIME_ALIGNABLE is '" + std::string(text) +
                           "'; expected true or false");
      }
      type.time_alignable = text == "true";
    }
    type.controlled_vocabulary = node.attribute("CONTROLLED_VOCABULARY_REF").value();
    type_ids_.insert(type.id);
    file_.linguistic_types.push_back(std::move(type));
    type_offsets_.push_back(tag_offset(node));
  }
  return {};
}

Result<void> Reader::read_constraints(pugi::xml_node root) const {
  // The four stereotypes are fixed by the format; a file may only restate them.
  for (const pugi::xml_node node : root.children("CONSTRAINT")) {
    auto stereotype = required(node, "STEREOTYPE");
    if (!stereotype) return std::unexpected(stereotype.error());
    if (!parse_constraint(*stereotype)) {
      return fail_at(
          node, ErrorCode::bad_value,
          "CONSTRAINT STEREOTYPE is '" + std::string(*stereotype) + "'; expected " + kConstraintNames);
    }
  }
  return {};
}

Result<void> Reader::read_vocabularies(pugi::xml_node root) {
  for (const pugi::xml_node node : root.children("CONTROLLED_VOCABULARY")) {
    EafVocabulary cv;
    auto id = required(node, "CV_ID");
    if (!id) return std::unexpected(id.error());
    cv.id = *id;
    // EAF 2.7: <CV_ENTRY CVE_ID? DESCRIPTION?>value</CV_ENTRY>.
    for (const pugi::xml_node entry : node.children("CV_ENTRY")) {
      cv.entries.push_back(EafVocabularyEntry{.id = entry.attribute("CVE_ID").value(),
                                              .value = entry.child_value(),
                                              .description = entry.attribute("DESCRIPTION").value(),
                                              .lang = {}});
    }
    // EAF 2.8+: <CV_ENTRY_ML CVE_ID><CVE_VALUE LANG_REF DESCRIPTION?>value</CVE_VALUE>...</CV_ENTRY_ML>;
    // the first language's value is kept.
    for (const pugi::xml_node entry : node.children("CV_ENTRY_ML")) {
      auto cve_id = required(entry, "CVE_ID");
      if (!cve_id) return std::unexpected(cve_id.error());
      const pugi::xml_node value = entry.child("CVE_VALUE");
      if (!value) {
        return fail_at(entry, ErrorCode::syntax,
                       "CV_ENTRY_ML '" + std::string(*cve_id) + "' has no CVE_VALUE; expected at least one");
      }
      cv.entries.push_back(EafVocabularyEntry{.id = std::string(*cve_id),
                                              .value = value.child_value(),
                                              .description = value.attribute("DESCRIPTION").value(),
                                              .lang = value.attribute("LANG_REF").value()});
    }
    cv_ids_.insert(cv.id);
    file_.vocabularies.push_back(std::move(cv));
  }
  for (std::size_t t = 0; t < file_.linguistic_types.size(); ++t) {
    const EafLinguisticType& type = file_.linguistic_types[t];
    if (type.controlled_vocabulary.empty()) continue;
    if (!cv_ids_.contains(type.controlled_vocabulary)) {
      return fail(ErrorCode::not_found, where(type_offsets_[t]),
                  "LINGUISTIC_TYPE '" + type.id + "' CONTROLLED_VOCABULARY_REF '" +
                      type.controlled_vocabulary + "' names no CONTROLLED_VOCABULARY");
    }
  }
  return {};
}

Result<void> Reader::read_tiers(pugi::xml_node root) {
  for (const pugi::xml_node node : root.children("TIER")) {
    EafTier tier;
    auto id = required(node, "TIER_ID");
    if (!id) return std::unexpected(id.error());
    auto type = required(node, "LINGUISTIC_TYPE_REF");
    if (!type) return std::unexpected(type.error());
    tier.id = *id;
    tier.linguistic_type = *type;
    tier.parent = node.attribute("PARENT_REF").value();
    tier.participant = node.attribute("PARTICIPANT").value();
    if (!tier_index_.try_emplace(tier.id, file_.tiers.size()).second) {
      return fail_at(node, ErrorCode::bad_value, "TIER_ID '" + tier.id + "' appears twice");
    }
    if (!type_ids_.contains(tier.linguistic_type)) {
      return fail_at(node, ErrorCode::not_found,
                     "TIER '" + tier.id + "' LINGUISTIC_TYPE_REF '" + tier.linguistic_type +
                         "' names no LINGUISTIC_TYPE");
    }
    file_.tiers.push_back(std::move(tier));
    sources_.emplace_back();
    tier_offsets_.push_back(tag_offset(node));
    for (const pugi::xml_node annotation : node.children("ANNOTATION")) {
      auto ok = read_annotation(annotation, file_.tiers.size() - 1);
      if (!ok) return ok;
    }
  }
  for (std::size_t t = 0; t < file_.tiers.size(); ++t) {
    const EafTier& tier = file_.tiers[t];
    if (!tier.parent.empty() && !tier_index_.contains(tier.parent)) {
      return fail(ErrorCode::not_found, where(tier_offsets_[t]),
                  "TIER '" + tier.id + "' PARENT_REF '" + tier.parent + "' names no TIER");
    }
  }
  return {};
}

Result<void> Reader::read_annotation(pugi::xml_node annotation, std::size_t tier_index) {
  EafAnnotation out;
  AnnotationSource src;
  pugi::xml_node node = annotation.child("ALIGNABLE_ANNOTATION");
  out.is_ref = !node;
  if (!node) node = annotation.child("REF_ANNOTATION");
  if (!node) {
    return fail_at(annotation, ErrorCode::syntax,
                   "ANNOTATION on tier '" + file_.tiers[tier_index].id +
                       "' holds neither ALIGNABLE_ANNOTATION nor REF_ANNOTATION; expected one");
  }
  src.offset = tag_offset(node);
  auto id = required(node, "ANNOTATION_ID");
  if (!id) return std::unexpected(id.error());
  out.id = *id;
  out.value = node.child("ANNOTATION_VALUE").child_value();
  if (out.is_ref) {
    auto ref = required(node, "ANNOTATION_REF");
    if (!ref) return std::unexpected(ref.error());
    out.ref = *ref;
  } else {
    for (int k = 0; k < 2; ++k) {
      const char* name = k == 0 ? "TIME_SLOT_REF1" : "TIME_SLOT_REF2";
      auto slot = required(node, name);
      if (!slot) return std::unexpected(slot.error());
      const auto found = slot_index_.find(std::string(*slot));
      if (found == slot_index_.end()) {
        return fail_at(node, ErrorCode::not_found,
                       "ALIGNABLE_ANNOTATION '" + out.id + "' " + name + " '" + std::string(*slot) +
                           "' names no TIME_SLOT in TIME_ORDER");
      }
      (k == 0 ? src.slots.begin : src.slots.end) = found->second;
    }
  }
  auto& annotations = file_.tiers[tier_index].annotations;
  if (!annotation_index_.try_emplace(out.id, AnnotationPlace{tier_index, annotations.size()}).second) {
    return fail_at(node, ErrorCode::bad_value, "ANNOTATION_ID '" + out.id + "' appears twice");
  }
  annotations.push_back(std::move(out));
  sources_[tier_index].push_back(src);
  return {};
}

Result<std::vector<std::size_t>> Reader::tiers_parents_first() const {
  // Depth of each tier below its root, walked iteratively and memoised; meeting a tier of the walk in
  // progress is a PARENT_REF cycle. Every PARENT_REF is known to name a tier (read_tiers checked it).
  const std::size_t n = file_.tiers.size();
  constexpr std::size_t kUnknown = static_cast<std::size_t>(-1);
  constexpr std::size_t kWalking = static_cast<std::size_t>(-2);
  std::vector<std::size_t> depth(n, kUnknown);
  std::vector<std::size_t> path;
  for (std::size_t t = 0; t < n; ++t) {
    path.clear();
    std::size_t cur = t;
    while (depth[cur] == kUnknown) {
      if (file_.tiers[cur].parent.empty()) {
        depth[cur] = 0;
        break;
      }
      depth[cur] = kWalking;
      path.push_back(cur);
      cur = tier_index_.at(file_.tiers[cur].parent);
    }
    if (depth[cur] == kWalking) {
      return fail(ErrorCode::bad_value, where(tier_offsets_[cur]),
                  "TIER '" + file_.tiers[cur].id + "' is its own ancestor through PARENT_REF");
    }
    std::size_t below = depth[cur];
    for (std::size_t i = path.size(); i-- > 0;) depth[path[i]] = ++below;
  }
  std::vector<std::size_t> order(n);
  for (std::size_t t = 0; t < n; ++t) order[t] = t;
  std::ranges::stable_sort(order, [&](std::size_t a, std::size_t b) { return depth[a] < depth[b]; });
  return order;
}

Result<void> Reader::time_alignable_annotations() {
  auto order = tiers_parents_first();
  if (!order) return std::unexpected(order.error());
  SlotTimes slots(std::move(declared_));
  std::vector<SlotSpan> spans;
  for (const std::size_t t : *order) {
    spans.clear();
    for (std::size_t i = 0; i < sources_[t].size(); ++i) {
      if (!file_.tiers[t].annotations[i].is_ref) spans.push_back(sources_[t][i].slots);
    }
    slots.propose_for_tier(spans);
  }
  for (std::size_t t = 0; t < file_.tiers.size(); ++t) {
    for (std::size_t i = 0; i < sources_[t].size(); ++i) {
      EafAnnotation& a = file_.tiers[t].annotations[i];
      if (a.is_ref) continue;
      const SlotSpan s = sources_[t][i].slots;
      a.start_ms = slots.time(s.begin);
      a.end_ms = slots.time(s.end);
      a.times_interpolated = !slots.declared(s.begin) || !slots.declared(s.end);
      if (a.end_ms < a.start_ms) {
        return fail(ErrorCode::bad_value, where(sources_[t][i].offset),
                    "ALIGNABLE_ANNOTATION '" + a.id + "' ends at " + std::to_string(a.end_ms) +
                        " ms before it starts at " + std::to_string(a.start_ms) +
                        " ms; expected TIME_SLOT_REF2 at or after TIME_SLOT_REF1");
      }
    }
  }
  return {};
}

Result<void> Reader::resolve_references() {
  // Each REF_ANNOTATION takes the times of the alignable annotation at the end of its ANNOTATION_REF
  // chain. The walk is iterative (chains may be long) and marks annotations done, so each is walked once.
  enum class State : std::uint8_t { pending, walking, done };
  std::vector<std::vector<State>> state(file_.tiers.size());
  for (std::size_t t = 0; t < file_.tiers.size(); ++t) {
    state[t].resize(file_.tiers[t].annotations.size());
    for (std::size_t i = 0; i < state[t].size(); ++i) {
      state[t][i] = file_.tiers[t].annotations[i].is_ref ? State::pending : State::done;
    }
  }
  std::vector<AnnotationPlace> path;
  for (std::size_t t = 0; t < file_.tiers.size(); ++t) {
    for (std::size_t i = 0; i < state[t].size(); ++i) {
      if (state[t][i] == State::done) continue;
      path.clear();
      AnnotationPlace cur{t, i};
      while (state[cur.tier][cur.index] == State::pending) {
        state[cur.tier][cur.index] = State::walking;
        path.push_back(cur);
        const EafAnnotation& a = file_.tiers[cur.tier].annotations[cur.index];
        const auto next = annotation_index_.find(a.ref);
        if (next == annotation_index_.end()) {
          return fail(ErrorCode::not_found, where(sources_[cur.tier][cur.index].offset),
                      "REF_ANNOTATION '" + a.id + "' ANNOTATION_REF '" + a.ref + "' names no annotation");
        }
        cur = next->second;
      }
      if (state[cur.tier][cur.index] == State::walking) {
        std::string cycle;
        const auto from = std::ranges::find_if(
            path, [&](const AnnotationPlace& p) { return p.tier == cur.tier && p.index == cur.index; });
        for (auto p = from; p != path.end(); ++p) {
          cycle += file_.tiers[p->tier].annotations[p->index].id + " -> ";
        }
        cycle += file_.tiers[cur.tier].annotations[cur.index].id;
        return fail(
            ErrorCode::bad_value, where(sources_[cur.tier][cur.index].offset),
            "REF_ANNOTATION chain is a cycle (" + cycle + "); expected it to end at an ALIGNABLE_ANNOTATION");
      }
      const EafAnnotation target = file_.tiers[cur.tier].annotations[cur.index];
      for (const AnnotationPlace& p : path) {
        EafAnnotation& a = file_.tiers[p.tier].annotations[p.index];
        a.start_ms = target.start_ms;
        a.end_ms = target.end_ms;
        a.times_interpolated = target.times_interpolated;
        state[p.tier][p.index] = State::done;
      }
    }
  }
  return {};
}

void Reader::sort_tiers() {
  for (auto& tier : file_.tiers) {
    std::ranges::stable_sort(tier.annotations, [](const EafAnnotation& a, const EafAnnotation& b) {
      return a.start_ms < b.start_ms;
    });
  }
}

Result<EafFile> Reader::run() {
  pugi::xml_document doc;
  auto root = parse(doc);
  if (!root) return std::unexpected(root.error());
  for (auto step : {&Reader::read_version, &Reader::read_header, &Reader::read_time_order,
                    &Reader::read_linguistic_types, &Reader::read_vocabularies, &Reader::read_tiers}) {
    auto ok = (this->*step)(*root);
    if (!ok) return std::unexpected(ok.error());
  }
  if (auto ok = read_constraints(*root); !ok) return std::unexpected(ok.error());
  if (auto ok = time_alignable_annotations(); !ok) return std::unexpected(ok.error());
  if (auto ok = resolve_references(); !ok) return std::unexpected(ok.error());
  sort_tiers();
  return std::move(file_);
}

}  // namespace

Result<EafFile> read_eaf(std::string_view xml, std::string_view source) {
  return Reader(xml, source).run();
}

Result<EafFile> read_eaf_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::io, path.string(), "cannot open the file for reading");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) return fail(ErrorCode::io, path.string(), "reading the file failed");
  return read_eaf(bytes.view(), path.string());
}

}  // namespace signcom::import
