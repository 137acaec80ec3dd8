#pragma once
// ELAN annotation format (EAF 2.7 to 3.0) reader.
// TIME_ORDER slots with and without TIME_VALUE (unaligned slots are interpolated as ELAN does, evenly
// between the nearest aligned slots on their tier), ALIGNABLE_ANNOTATION and REF_ANNOTATION (reference
// chains resolved to the times of the annotation they depend on), PARENT_REF, linguistic types with
// their constraints, controlled vocabularies.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::import {

enum class EafConstraint : std::uint8_t {
  none,  // independent, time-alignable tier
  time_subdivision,
  symbolic_subdivision,
  symbolic_association,
  included_in,
};

struct EafLinguisticType {
  std::string id;
  EafConstraint constraint = EafConstraint::none;
  bool time_alignable = true;
  std::string controlled_vocabulary;  // CONTROLLED_VOCABULARY_REF, empty when none
};

struct EafVocabularyEntry {
  std::string id;  // CVE_ID (empty in EAF 2.7 files)
  std::string value;
  std::string description;
  std::string lang;  // LANG_REF of the value kept (EAF 2.8+: the first CVE_VALUE), empty in EAF 2.7
};

struct EafVocabulary {
  std::string id;
  std::vector<EafVocabularyEntry> entries;
};

struct EafAnnotation {
  std::string id;  // ANNOTATION_ID
  std::int64_t start_ms = 0;
  std::int64_t end_ms = 0;
  std::string value;  // ANNOTATION_VALUE
  std::string ref;    // ANNOTATION_REF for REF_ANNOTATION, empty for ALIGNABLE_ANNOTATION
  bool is_ref = false;
  bool times_interpolated = false;  // a bound came from a slot without TIME_VALUE
};

struct EafTier {
  std::string id;               // TIER_ID
  std::string linguistic_type;  // LINGUISTIC_TYPE_REF
  std::string parent;           // PARENT_REF, empty when independent
  std::string participant;
  std::vector<EafAnnotation> annotations;  // sorted by start time
};

struct EafFile {
  std::string version;  // VERSION attribute ("2.7", "2.8", "3.0")
  std::string time_units = "milliseconds";
  std::vector<std::string> media_urls;
  std::vector<EafLinguisticType> linguistic_types;
  std::vector<EafVocabulary> vocabularies;
  std::vector<EafTier> tiers;

  std::size_t annotation_count() const;
  const EafTier* find_tier(std::string_view id) const;
};

Result<EafFile> read_eaf(std::string_view xml, std::string_view source);
Result<EafFile> read_eaf_file(const std::filesystem::path& path);

}  // namespace signcom::import
