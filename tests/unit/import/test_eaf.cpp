// Tests of the EAF reader: a real ELAN 3.0 file checked against an independent reader, hand-made files
// for EAF 2.7, unaligned slots, reference chains and each error, and robustness on damaged input.

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <string_view>

#include "signcom/import/eaf.h"

namespace signcom::import {
namespace {

std::string data_path(std::string_view name) {
  return std::string(SIGNCOM_TEST_DATA) + "/eaf/" + std::string(name);
}

std::string slurp(std::string_view name) {
  std::ifstream in(data_path(name), std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const EafAnnotation* find_annotation(const EafTier& tier, std::string_view id) {
  for (const auto& a : tier.annotations) {
    if (a.id == id) return &a;
  }
  return nullptr;
}

bool sorted_by_start(const EafTier& tier) {
  for (std::size_t i = 1; i < tier.annotations.size(); ++i) {
    if (tier.annotations[i].start_ms < tier.annotations[i - 1].start_ms) return false;
  }
  return true;
}

// ---- childproject.eaf (ELAN 3.0, LAAC-LSCP/ChildProject tests/data, MIT) ----
//
// Expected values were produced by pympi-ling 1.70.2 (pympi.Elan.Eaf, in build/pyenv):
//   tier sizes: len(eaf.tiers[t][0]) + len(eaf.tiers[t][1]), parents/participants from eaf.tiers[t][2];
//   aligned times: eaf.timeslots[ts] of the annotation's TIME_SLOT_REF1/2;
//   REF annotation times: eaf.get_ref_annotation_data_for_tier(t), which takes the times of the parent
//   annotation named by ANNOTATION_REF (one level: every REF_ANNOTATION of this file refers to an aligned
//   annotation); the ids were paired by following eaf.tiers[t][1][id][0] to the aligned annotation.
struct TierFact {
  const char* id;
  std::size_t annotations;
  const char* parent;
  const char* participant;
  const char* linguistic_type;
};
constexpr TierFact kChildProjectTiers[] = {
    {"CHI", 67, "", "Child", "transcription"},
    {"FA1", 58, "", "Mother", "transcription"},
    {"vcm@CHI", 67, "CHI", "CHI", "VCM"},
    {"vcm@FA1", 58, "FA1", "FA1", "VCM"},
    {"code_periodic", 15, "", "", "transcription"},
    {"context_periodic", 15, "", "", "transcription"},
    {"code_num_periodic", 15, "", "", "transcription"},
    {"Remember-me", 25, "", "Remember-me", "transcription"},
    {"FA2", 51, "", "MULTI", "transcription"},
    {"vcm@FA2", 51, "FA2", "FA2", "VCM"},
    {"MA1", 5, "", "MULTI", "transcription"},
    {"vcm@MA1", 5, "MA1", "MA1", "VCM"},
    {"MC1", 41, "", "MULTI", "transcription"},
    {"vcm@MC1", 41, "MC1", "MC1", "VCM"},
};

struct AnnotationFact {
  const char* tier;
  const char* id;
  std::int64_t start_ms;
  std::int64_t end_ms;
  const char* value;
  const char* ref;
};
constexpr AnnotationFact kChildProjectAnnotations[] = {
    {"CHI", "a209", 2040011, 2041402, "0.", ""},
    {"CHI", "a222", 20089511, 20092278, "0.", ""},
    {"CHI", "a255", 38084006, 38085410, "0.", ""},
    {"Remember-me", "a553", 2007513, 2008413, "FA1", ""},
    {"Remember-me", "a569", 16396453, 16398293, "FA1", ""},
    {"code_num_periodic", "a3", 2040000, 2100000, "periodic1", ""},
    {"code_num_periodic", "a45", 52440000, 52500000, "periodic15", ""},
    {"MC1", "a200", 16456625, 16457338, "0.", ""},
    {"vcm@CHI", "a293", 2040011, 2041402, "C", "a209"},
    {"vcm@FA2", "a444", 2052379, 2054899, "C", "a421"},
    {"vcm@FA2", "a494", 34498204, 34498983, "C", "a443"},
    {"vcm@MC1", "a532", 16456625, 16457338, "C", "a200"},
    {"vcm@MC1", "a552", 30886696, 30887208, "N", "a511"},
};

TEST(EafChildProject, TiersAndCountsMatchPympi) {
  auto eaf = read_eaf_file(data_path("childproject.eaf"));
  ASSERT_TRUE(eaf) << eaf.error().to_string();
  EXPECT_EQ(eaf->version, "3.0");
  EXPECT_EQ(eaf->time_units, "milliseconds");
  ASSERT_EQ(eaf->tiers.size(), 14u);
  EXPECT_EQ(eaf->annotation_count(), 514u);
  for (std::size_t i = 0; i < std::size(kChildProjectTiers); ++i) {
    const TierFact& f = kChildProjectTiers[i];
    SCOPED_TRACE(f.id);
    EXPECT_EQ(eaf->tiers[i].id, f.id);  // document order is kept
    const EafTier* tier = eaf->find_tier(f.id);
    ASSERT_NE(tier, nullptr);
    EXPECT_EQ(tier->annotations.size(), f.annotations);
    EXPECT_EQ(tier->parent, f.parent);
    EXPECT_EQ(tier->participant, f.participant);
    EXPECT_EQ(tier->linguistic_type, f.linguistic_type);
    EXPECT_TRUE(sorted_by_start(*tier));
  }
  EXPECT_EQ(eaf->find_tier("nope"), nullptr);
}

TEST(EafChildProject, AnnotationTimesMatchPympi) {
  auto eaf = read_eaf_file(data_path("childproject.eaf"));
  ASSERT_TRUE(eaf) << eaf.error().to_string();
  for (const AnnotationFact& f : kChildProjectAnnotations) {
    SCOPED_TRACE(f.id);
    const EafTier* tier = eaf->find_tier(f.tier);
    ASSERT_NE(tier, nullptr);
    const EafAnnotation* a = find_annotation(*tier, f.id);
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->start_ms, f.start_ms);
    EXPECT_EQ(a->end_ms, f.end_ms);
    EXPECT_EQ(a->value, f.value);
    EXPECT_EQ(a->ref, f.ref);
    EXPECT_EQ(a->is_ref, std::string_view(f.ref) != "");
    EXPECT_FALSE(a->times_interpolated);  // every slot of this file has a TIME_VALUE
  }
  // First and last of a tier after sorting (pympi: sorted(get_annotation_data_for_tier('FA1'))).
  const EafTier* fa1 = eaf->find_tier("FA1");
  ASSERT_NE(fa1, nullptr);
  EXPECT_EQ(fa1->annotations.front().start_ms, 2061245);
  EXPECT_EQ(fa1->annotations.front().end_ms, 2062770);
  EXPECT_EQ(fa1->annotations.back().start_ms, 38099160);
  EXPECT_EQ(fa1->annotations.back().end_ms, 38100008);
}

TEST(EafChildProject, TypesVocabulariesAndMedia) {
  auto eaf = read_eaf_file(data_path("childproject.eaf"));
  ASSERT_TRUE(eaf) << eaf.error().to_string();
  ASSERT_EQ(eaf->linguistic_types.size(), 2u);
  EXPECT_EQ(eaf->linguistic_types[0].id, "VCM");
  EXPECT_EQ(eaf->linguistic_types[0].constraint, EafConstraint::symbolic_association);
  EXPECT_FALSE(eaf->linguistic_types[0].time_alignable);
  EXPECT_EQ(eaf->linguistic_types[0].controlled_vocabulary, "vcm");
  EXPECT_EQ(eaf->linguistic_types[1].id, "transcription");
  EXPECT_EQ(eaf->linguistic_types[1].constraint, EafConstraint::none);
  EXPECT_TRUE(eaf->linguistic_types[1].time_alignable);
  // Four external vocabularies (EXT_REF): declared, entries held elsewhere.
  ASSERT_EQ(eaf->vocabularies.size(), 4u);
  EXPECT_EQ(eaf->vocabularies[3].id, "vcm");
  EXPECT_TRUE(eaf->vocabularies[3].entries.empty());
  ASSERT_EQ(eaf->media_urls.size(), 1u);
  EXPECT_EQ(eaf->media_urls[0],
            "file:///Users/blandinedecibeins/Dropbox/laac-solis-BC1/1_CW2_CH2_AJ15_AJ09_190731_1.wav");
}

// ---- subdivision_v27.eaf (hand-made EAF 2.7) ----
//
// Gloss a1 [1000, 1600] is subdivided on Phase into a3, a4, a5 through unaligned slots ts2 and ts4: the
// three share 600 ms evenly, so ts2 = 1200 and ts4 = 1400. Gloss a2 [2000, 2301] is split into a6, a7 by
// unaligned ts7: 2000 + 301 / 2 rounded toward zero = 2150. Subphase subdivides Phase a4 [ts2, ts4] through
// unaligned ts3; Phase's proposed times anchor it (parents first), so ts3 = (1200 + 1400) / 2 = 1300.
// Hand -> Handshape -> Thumb is a REF chain of depth 3 ending at a1; pympi-ling 1.70.2's
// get_ref_annotation_data_for_tier gives (1000, 1600) for each of the three (pympi gives None for the
// unaligned slots, so it is no oracle for the proposed times).
TEST(EafSubdivision, UnalignedSlotsAreSpreadEvenlyAlongTheChain) {
  auto eaf = read_eaf_file(data_path("subdivision_v27.eaf"));
  ASSERT_TRUE(eaf) << eaf.error().to_string();
  EXPECT_EQ(eaf->version, "2.7");
  struct Expect {
    const char* tier;
    const char* id;
    std::int64_t start, end;
    bool interpolated;
  };
  const Expect expected[] = {
      {"Gloss", "a1", 1000, 1600, false},   {"Gloss", "a2", 2000, 2301, false},
      {"Phase", "a3", 1000, 1200, true},    {"Phase", "a4", 1200, 1400, true},
      {"Phase", "a5", 1400, 1600, true},    {"Phase", "a6", 2000, 2150, true},
      {"Phase", "a7", 2150, 2301, true},    {"Subphase", "a8", 1200, 1300, true},
      {"Subphase", "a9", 1300, 1400, true},
  };
  for (const Expect& e : expected) {
    SCOPED_TRACE(e.id);
    const EafTier* tier = eaf->find_tier(e.tier);
    ASSERT_NE(tier, nullptr);
    const EafAnnotation* a = find_annotation(*tier, e.id);
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->start_ms, e.start);
    EXPECT_EQ(a->end_ms, e.end);
    EXPECT_EQ(a->times_interpolated, e.interpolated);
  }
  // Gloss lists a2 before a1 in the file; the reader sorts by start time.
  const EafTier* gloss = eaf->find_tier("Gloss");
  ASSERT_NE(gloss, nullptr);
  EXPECT_EQ(gloss->annotations[0].id, "a1");
  EXPECT_EQ(gloss->annotations[0].value, "BONJOUR");
  EXPECT_EQ(gloss->participant, "S1");
  EXPECT_EQ(eaf->find_tier("Subphase")->parent, "Phase");
  ASSERT_EQ(eaf->media_urls.size(), 1u);
  EXPECT_EQ(eaf->media_urls[0], "file:///corpus/take01.mp4");
}

TEST(EafSubdivision, RefChainOfDepthThreeTakesTheAlignedTimes) {
  auto eaf = read_eaf_file(data_path("subdivision_v27.eaf"));
  ASSERT_TRUE(eaf) << eaf.error().to_string();
  const char* tiers[] = {"Hand", "Handshape", "Thumb"};
  const char* refs[] = {"a1", "a10", "a11"};
  const char* values[] = {"right", "flat", "open"};
  for (int i = 0; i < 3; ++i) {
    const EafTier* tier = eaf->find_tier(tiers[i]);
    ASSERT_NE(tier, nullptr);
    ASSERT_EQ(tier->annotations.size(), 1u);
    const EafAnnotation& a = tier->annotations[0];
    EXPECT_TRUE(a.is_ref);
    EXPECT_EQ(a.ref, refs[i]);
    EXPECT_EQ(a.value, values[i]);
    EXPECT_EQ(a.start_ms, 1000);
    EXPECT_EQ(a.end_ms, 1600);
  }
}

TEST(EafSubdivision, Eaf27VocabularyAndConstraints) {
  auto eaf = read_eaf_file(data_path("subdivision_v27.eaf"));
  ASSERT_TRUE(eaf) << eaf.error().to_string();
  ASSERT_EQ(eaf->linguistic_types.size(), 3u);
  EXPECT_EQ(eaf->linguistic_types[0].controlled_vocabulary, "glosses");
  EXPECT_EQ(eaf->linguistic_types[1].constraint, EafConstraint::time_subdivision);
  EXPECT_EQ(eaf->linguistic_types[2].constraint, EafConstraint::symbolic_association);
  ASSERT_EQ(eaf->vocabularies.size(), 1u);
  const EafVocabulary& cv = eaf->vocabularies[0];
  EXPECT_EQ(cv.id, "glosses");
  ASSERT_EQ(cv.entries.size(), 2u);
  EXPECT_EQ(cv.entries[0].value, "BONJOUR");
  EXPECT_EQ(cv.entries[0].description, "greeting");
  EXPECT_EQ(cv.entries[0].id, "");
  EXPECT_EQ(cv.entries[1].value, "MERCI");
}

TEST(EafVocabulary, Eaf30MultilingualEntriesKeepTheFirstValue) {
  auto eaf = read_eaf_file(data_path("cv_ml_v30.eaf"));
  ASSERT_TRUE(eaf) << eaf.error().to_string();
  ASSERT_EQ(eaf->vocabularies.size(), 1u);
  const EafVocabulary& cv = eaf->vocabularies[0];
  ASSERT_EQ(cv.entries.size(), 2u);
  EXPECT_EQ(cv.entries[0].id, "cveid1");
  EXPECT_EQ(cv.entries[0].value, "MAISON");
  EXPECT_EQ(cv.entries[0].lang, "fra");
  EXPECT_EQ(cv.entries[0].description, "habitation");
  EXPECT_EQ(cv.entries[1].value, "<PAUSE>");  // entities decoded
  EXPECT_TRUE(eaf->media_urls.empty());
}

// ---- errors ----

TEST(EafErrors, ReferenceCycleIsNamed) {
  auto eaf = read_eaf_file(data_path("refs_cycle.eaf"));
  ASSERT_FALSE(eaf);
  EXPECT_EQ(eaf.error().code, ErrorCode::bad_value);
  EXPECT_EQ(eaf.error().where, data_path("refs_cycle.eaf") + ":17:13");
  EXPECT_NE(eaf.error().message.find("a2 -> a4 -> a3 -> a2"), std::string::npos) << eaf.error().message;
}

TEST(EafErrors, DanglingReferenceIsNamed) {
  auto eaf = read_eaf_file(data_path("refs_dangling.eaf"));
  ASSERT_FALSE(eaf);
  EXPECT_EQ(eaf.error().code, ErrorCode::not_found);
  EXPECT_EQ(eaf.error().where, data_path("refs_dangling.eaf") + ":31:13");
  EXPECT_NE(eaf.error().message.find("'a99'"), std::string::npos) << eaf.error().message;
}

TEST(EafErrors, WrongVersionNamesFoundAndSupported) {
  auto eaf = read_eaf_file(data_path("version_26.eaf"));
  ASSERT_FALSE(eaf);
  EXPECT_EQ(eaf.error().code, ErrorCode::bad_version);
  EXPECT_NE(eaf.error().message.find("'2.6'"), std::string::npos);
  EXPECT_NE(eaf.error().message.find("2.7 to 3.0"), std::string::npos);
}

TEST(EafErrors, MalformedXmlGivesLineAndColumn) {
  auto eaf = read_eaf_file(data_path("malformed.eaf"));
  ASSERT_FALSE(eaf);
  EXPECT_EQ(eaf.error().code, ErrorCode::syntax);
  // Line 11 closes ANNOTATION_VALUE with </ANNOTATION_VALUEX>: pugixml stops at the tag's name, column 39.
  EXPECT_EQ(eaf.error().where, data_path("malformed.eaf") + ":11:39");
  EXPECT_NE(eaf.error().message.find("mismatch"), std::string::npos) << eaf.error().message;
}

TEST(EafErrors, MissingFileIsIo) {
  auto eaf = read_eaf_file(data_path("does_not_exist.eaf"));
  ASSERT_FALSE(eaf);
  EXPECT_EQ(eaf.error().code, ErrorCode::io);
}

// A small valid document; each case below breaks one thing in it.
constexpr std::string_view kSmall =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<ANNOTATION_DOCUMENT FORMAT=\"3.0\" VERSION=\"3.0\">\n"
    "<HEADER TIME_UNITS=\"milliseconds\"/>\n"
    "<TIME_ORDER><TIME_SLOT TIME_SLOT_ID=\"ts1\" TIME_VALUE=\"100\"/>"
    "<TIME_SLOT TIME_SLOT_ID=\"ts2\" TIME_VALUE=\"300\"/></TIME_ORDER>\n"
    "<TIER LINGUISTIC_TYPE_REF=\"main\" TIER_ID=\"G\">\n"
    "<ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID=\"a1\" TIME_SLOT_REF1=\"ts1\" TIME_SLOT_REF2=\"ts2\">"
    "<ANNOTATION_VALUE>V</ANNOTATION_VALUE></ALIGNABLE_ANNOTATION></ANNOTATION>\n"
    "</TIER>\n"
    "<TIER LINGUISTIC_TYPE_REF=\"assoc\" PARENT_REF=\"G\" TIER_ID=\"R\">\n"
    "<ANNOTATION><REF_ANNOTATION ANNOTATION_ID=\"a2\" ANNOTATION_REF=\"a1\">"
    "<ANNOTATION_VALUE>W</ANNOTATION_VALUE></REF_ANNOTATION></ANNOTATION>\n"
    "</TIER>\n"
    "<LINGUISTIC_TYPE LINGUISTIC_TYPE_ID=\"main\" TIME_ALIGNABLE=\"true\"/>\n"
    "<LINGUISTIC_TYPE CONSTRAINTS=\"Symbolic_Association\" LINGUISTIC_TYPE_ID=\"assoc\" "
    "TIME_ALIGNABLE=\"false\"/>\n"
    "</ANNOTATION_DOCUMENT>\n";

std::string replaced(std::string_view from, std::string_view to) {
  std::string s(kSmall);
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(EafErrors, SmallDocumentReads) {
  auto eaf = read_eaf(kSmall, "small.eaf");
  ASSERT_TRUE(eaf) << eaf.error().to_string();
  EXPECT_EQ(eaf->find_tier("R")->annotations[0].start_ms, 100);
  EXPECT_EQ(eaf->find_tier("R")->annotations[0].end_ms, 300);
}

TEST(EafErrors, EachBrokenFieldIsReported) {
  struct Case {
    const char* from;
    const char* to;
    ErrorCode code;
    const char* where;
    const char* says;
  };
  const Case cases[] = {
      {" TIME_SLOT_REF1=\"ts1\"", "", ErrorCode::syntax, "small.eaf:6:13", "TIME_SLOT_REF1"},
      {"TIME_SLOT_REF2=\"ts2\"", "TIME_SLOT_REF2=\"ts9\"", ErrorCode::not_found, "small.eaf:6:13", "'ts9'"},
      {"TIME_VALUE=\"300\"", "TIME_VALUE=\"50\"", ErrorCode::bad_value, "small.eaf:6:13", "before it starts"},
      {"TIME_VALUE=\"300\"", "TIME_VALUE=\"3x\"", ErrorCode::bad_value, "small.eaf:4:61", "TIME_VALUE"},
      {"TIME_VALUE=\"300\"", "TIME_VALUE=\"-3\"", ErrorCode::bad_value, "small.eaf:4:61", "TIME_VALUE"},
      {"FORMAT=\"3.0\"", "FORMAT=\"3.1\"", ErrorCode::bad_version, "small.eaf:2:1", "'3.1'"},
      {"FORMAT=\"3.0\" VERSION=\"3.0\"", "", ErrorCode::bad_version, "small.eaf:2:1", "FORMAT"},
      {"milliseconds", "PAL-frames", ErrorCode::unsupported, "small.eaf:3:1", "PAL-frames"},
      {"PARENT_REF=\"G\"", "PARENT_REF=\"X\"", ErrorCode::not_found, "small.eaf:8:1", "'X'"},
      {"ANNOTATION_REF=\"a1\"", "ANNOTATION_REF=\"a2\"", ErrorCode::bad_value, "small.eaf:9:13", "a2 -> a2"},
      {"ANNOTATION_ID=\"a2\"", "ANNOTATION_ID=\"a1\"", ErrorCode::bad_value, "small.eaf:9:13", "twice"},
      {"LINGUISTIC_TYPE_REF=\"main\"", "LINGUISTIC_TYPE_REF=\"other\"", ErrorCode::not_found, "small.eaf:5:1",
       "'other'"},
      {"Symbolic_Association", "Sideways", ErrorCode::bad_value, "small.eaf:12:1", "Sideways"},
      {"TIME_ALIGNABLE=\"true\"", "TIME_ALIGNABLE=\"yes\"", ErrorCode::bad_value, "small.eaf:11:1", "'yes'"},
      {"TIER_ID=\"R\"", "TIER_ID=\"G\"", ErrorCode::bad_value, "small.eaf:8:1", "twice"},
      {"TIER_ID=\"G\">", "TIER_ID=\"G\" PARENT_REF=\"R\">", ErrorCode::bad_value, "small.eaf:5:1",
       "ancestor"},
      // The parser notices at the closing tag (line 13, its name after "</").
      {"ANNOTATION_DOCUMENT FORMAT", "DOC FORMAT", ErrorCode::syntax, "small.eaf:13:3", "mismatch"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.from) + " -> " + c.to);
    const std::string doc = replaced(c.from, c.to);
    auto eaf = read_eaf(doc, "small.eaf");
    ASSERT_FALSE(eaf);
    EXPECT_EQ(eaf.error().code, c.code) << eaf.error().to_string();
    EXPECT_EQ(eaf.error().where, c.where) << eaf.error().to_string();
    EXPECT_NE(eaf.error().message.find(c.says), std::string::npos) << eaf.error().to_string();
  }
}

TEST(EafErrors, WrongRootElementIsSyntax) {
  auto eaf = read_eaf("<?xml version=\"1.0\"?>\n<html/>\n", "x.eaf");
  ASSERT_FALSE(eaf);
  EXPECT_EQ(eaf.error().code, ErrorCode::syntax);
  EXPECT_EQ(eaf.error().where, "x.eaf:2:1");
}

// A Time_Subdivision of [0, 1000] into 1000 annotations through 999 unaligned slots, and a REF chain of
// 20000 annotations on one tier: every boundary lands on k ms, and deep chains are resolved without
// recursion.
TEST(EafSubdivision, LongChainsAreSpreadAndResolved) {
  constexpr int kParts = 1000;
  constexpr int kRefs = 20000;
  std::string doc =
      "<ANNOTATION_DOCUMENT VERSION=\"2.8\" FORMAT=\"2.8\"><HEADER/><TIME_ORDER>"
      "<TIME_SLOT TIME_SLOT_ID=\"t0\" TIME_VALUE=\"0\"/>";
  for (int k = 1; k < kParts; ++k) doc += "<TIME_SLOT TIME_SLOT_ID=\"t" + std::to_string(k) + "\"/>";
  doc += "<TIME_SLOT TIME_SLOT_ID=\"t" + std::to_string(kParts) + "\" TIME_VALUE=\"1000\"/></TIME_ORDER>";
  doc +=
      "<TIER TIER_ID=\"G\" LINGUISTIC_TYPE_REF=\"m\">"
      "<ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID=\"g\" "
      "TIME_SLOT_REF1=\"t0\" TIME_SLOT_REF2=\"t" +
      std::to_string(kParts) + "\"/></ANNOTATION></TIER>";
  doc += "<TIER TIER_ID=\"S\" PARENT_REF=\"G\" LINGUISTIC_TYPE_REF=\"s\">";
  for (int k = 0; k < kParts; ++k) {
    doc += "<ANNOTATION><ALIGNABLE_ANNOTATION ANNOTATION_ID=\"s" + std::to_string(k) +
           "\" TIME_SLOT_REF1=\"t" + std::to_string(k) + "\" TIME_SLOT_REF2=\"t" + std::to_string(k + 1) +
           "\"/></ANNOTATION>";
  }
  doc += "</TIER><TIER TIER_ID=\"R\" PARENT_REF=\"G\" LINGUISTIC_TYPE_REF=\"r\">";
  for (int k = kRefs - 1; k >= 0; --k) {
    const std::string ref = k == 0 ? "g" : "r" + std::to_string(k - 1);
    doc += "<ANNOTATION><REF_ANNOTATION ANNOTATION_ID=\"r" + std::to_string(k) + "\" ANNOTATION_REF=\"" +
           ref + "\"/></ANNOTATION>";
  }
  doc +=
      "</TIER><LINGUISTIC_TYPE LINGUISTIC_TYPE_ID=\"m\"/>"
      "<LINGUISTIC_TYPE LINGUISTIC_TYPE_ID=\"s\" CONSTRAINTS=\"Time_Subdivision\"/>"
      "<LINGUISTIC_TYPE LINGUISTIC_TYPE_ID=\"r\" CONSTRAINTS=\"Symbolic_Association\" "
      "TIME_ALIGNABLE=\"false\"/>"
      "</ANNOTATION_DOCUMENT>";
  auto eaf = read_eaf(doc, "long.eaf");
  ASSERT_TRUE(eaf) << eaf.error().to_string();
  const EafTier* sub = eaf->find_tier("S");
  ASSERT_NE(sub, nullptr);
  ASSERT_EQ(sub->annotations.size(), static_cast<std::size_t>(kParts));
  for (int k = 0; k < kParts; ++k) {
    ASSERT_EQ(sub->annotations[static_cast<std::size_t>(k)].start_ms, k);
    ASSERT_EQ(sub->annotations[static_cast<std::size_t>(k)].end_ms, k + 1);
  }
  const EafTier* refs = eaf->find_tier("R");
  ASSERT_NE(refs, nullptr);
  for (const auto& a : refs->annotations) {
    ASSERT_EQ(a.start_ms, 0);
    ASSERT_EQ(a.end_ms, 1000);
  }
}

// ---- robustness ----

TEST(EafRobustness, EveryTruncationFailsCleanly) {
  // Every proper prefix is rejected (the root element cannot be closed) with a located error.
  const std::string_view full = kSmall.substr(0, kSmall.rfind('>') + 1);
  for (std::size_t n = 0; n < full.size(); ++n) {
    auto eaf = read_eaf(full.substr(0, n), "cut.eaf");
    ASSERT_FALSE(eaf) << "prefix of " << n << " bytes was accepted";
    EXPECT_TRUE(eaf.error().code == ErrorCode::syntax || eaf.error().code == ErrorCode::truncated)
        << eaf.error().to_string();
    EXPECT_EQ(eaf.error().where.rfind("cut.eaf:", 0), 0u);
  }
  EXPECT_TRUE(read_eaf(full, "cut.eaf"));
  // Cut inside the closing tag and inside an attribute value: reported as truncated, not as syntax.
  EXPECT_EQ(read_eaf(full.substr(0, full.size() - 3), "cut.eaf").error().code, ErrorCode::truncated);
  EXPECT_EQ(read_eaf(full.substr(0, full.find("ts1") + 1), "cut.eaf").error().code, ErrorCode::truncated);
  EXPECT_EQ(read_eaf("", "cut.eaf").error().code, ErrorCode::syntax);  // no document at all
}

TEST(EafRobustness, RandomMutationsNeverCrash) {
  const std::string original = slurp("subdivision_v27.eaf");
  ASSERT_FALSE(original.empty());
  std::mt19937 rng(20240607);
  std::uniform_int_distribution<std::size_t> pos(0, original.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  const char* tokens[] = {"\"", "<", ">", "/", "ts2", "a1", "a11", "\"\"", "&", "\0", "TIME_VALUE=\"9\" "};
  std::uniform_int_distribution<std::size_t> token(0, std::size(tokens) - 1);
  int accepted = 0;
  for (int round = 0; round < 3000; ++round) {
    std::string s = original;
    const int edits = 1 + round % 4;
    for (int e = 0; e < edits; ++e) {
      const std::size_t p = pos(rng) % s.size();
      switch (round % 3) {
        case 0:
          s[p] = static_cast<char>(byte(rng));
          break;
        case 1:
          s.erase(p, 1 + p % 7);
          break;
        default:
          s.insert(p, tokens[token(rng)]);
          break;
      }
      if (s.empty()) s = "<";
    }
    auto eaf = read_eaf(s, "mut.eaf");
    if (eaf) {
      ++accepted;
      for (const auto& tier : eaf->tiers) {
        EXPECT_TRUE(sorted_by_start(tier));
        for (const auto& a : tier.annotations) EXPECT_LE(a.start_ms, a.end_ms);
      }
    } else {
      EXPECT_FALSE(eaf.error().where.empty());
      EXPECT_FALSE(eaf.error().message.empty());
    }
  }
  // Some mutations land in text content and must still read.
  EXPECT_GT(accepted, 0);
}

TEST(EafRobustness, ArbitraryBytesNeverCrash) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int round = 0; round < 500; ++round) {
    std::string s(static_cast<std::size_t>(round), '\0');
    for (char& c : s) c = static_cast<char>(byte(rng));
    EXPECT_FALSE(read_eaf(s, "noise.eaf"));
  }
}

}  // namespace
}  // namespace signcom::import
