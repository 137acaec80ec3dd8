// Loading tests/data/corpus (two hand-made takes) into MotionIDs; part assignment; annotation
// mapping, field attachment and the errors of load_corpus.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "signcom/corpus/corpus.h"

namespace signcom::corpus {
namespace {

const std::filesystem::path kDir = std::filesystem::path(SIGNCOM_TEST_DATA) / "corpus";
constexpr PartMask kRight = part_bit(BodyPart::RightUpper) | part_bit(BodyPart::RightFingers);
constexpr PartMask kLeft = part_bit(BodyPart::LeftUpper) | part_bit(BodyPart::LeftFingers);

Manifest tiny_manifest() {
  auto m = load_manifest(kDir / "corpus.toml");
  EXPECT_TRUE(m.has_value()) << m.error().to_string();
  return m ? *m : Manifest{};
}

const index::IndexEntry* find_entry(const Corpus& c, std::string_view gloss, std::uint32_t seq) {
  for (const auto& e : c.entries)
    if (e.gloss == gloss && e.sequence == seq) return &e;
  return nullptr;
}

std::string field(const index::IndexEntry& e, std::string_view key) {
  for (const auto& [k, v] : e.fields)
    if (k == key) return v;
  return "";
}

TEST(Corpus, TinyCorpusLoadsToTheExpectedMotionIds) {
  const auto c = load_corpus(tiny_manifest());
  ASSERT_TRUE(c.has_value()) << c.error().to_string();
  ASSERT_EQ(c->takes.size(), 2u);
  EXPECT_EQ(c->takes[0].name, "take01");
  EXPECT_EQ(c->takes[0].motion.frame_count, 100u);
  EXPECT_EQ(c->takes[1].motion.frame_count, 50u);
  EXPECT_FALSE(c->takes[0].markers.has_value());
  EXPECT_EQ(c->skeleton.joint_count(), 17u);
  ASSERT_EQ(c->entries.size(), 5u);

  // take01 (no offset, 100 Hz): RH BONJOUR 100-400 ms, MERCI 500-900 ms, LH POINT 700-1000 ms;
  // phonetic on RH-phon (REF_ANNOTATION children), grammatical "question" 600-800 ms overlaps
  // MERCI and POINT. Times as pympi-ling 1.70 reads the EAF files.
  const auto* bonjour = find_entry(*c, "BONJOUR", 0);
  ASSERT_NE(bonjour, nullptr);
  EXPECT_EQ(bonjour->frame_in, 10u);
  EXPECT_EQ(bonjour->frame_out, 40u);
  EXPECT_EQ(bonjour->parts, kRight);
  EXPECT_EQ(bonjour->tier, "RH-gloss");
  EXPECT_EQ(field(*bonjour, "phonetic"), "flat-B");
  EXPECT_EQ(field(*bonjour, "grammatical"), "");

  const auto* merci = find_entry(*c, "MERCI", 0);
  ASSERT_NE(merci, nullptr);
  EXPECT_EQ(merci->frame_in, 50u);
  EXPECT_EQ(merci->frame_out, 90u);
  EXPECT_EQ(field(*merci, "phonetic"), "B-hand");
  EXPECT_EQ(field(*merci, "grammatical"), "question");

  const auto* point = find_entry(*c, "POINT", 0);
  ASSERT_NE(point, nullptr);
  EXPECT_EQ(point->frame_in, 70u);
  EXPECT_EQ(point->frame_out, 100u);
  EXPECT_EQ(point->parts, kLeft);
  EXPECT_EQ(point->tier, "LH-gloss");
  EXPECT_EQ(field(*point, "grammatical"), "question");
  EXPECT_EQ(field(*point, "phonetic"), "");  // RH-phon hangs under RH-gloss only

  // take02, eaf_offset 0.1 s: BONJOUR 0-200 ms -> frames [10, 30); MERCI 300-450 ms -> [40, 55),
  // clamped to the take's 50 frames with a warning.
  const auto* b2 = find_entry(*c, "BONJOUR", 1);
  ASSERT_NE(b2, nullptr);
  EXPECT_EQ(b2->frame_in, 10u);
  EXPECT_EQ(b2->frame_out, 30u);
  EXPECT_EQ(field(*b2, "phonetic"), "flat-B");
  const auto* m2 = find_entry(*c, "MERCI", 1);
  ASSERT_NE(m2, nullptr);
  EXPECT_EQ(m2->frame_in, 40u);
  EXPECT_EQ(m2->frame_out, 50u);
  ASSERT_EQ(c->warnings.size(), 1u);
  EXPECT_EQ(c->warnings[0].code, ErrorCode::out_of_bounds);
  EXPECT_NE(c->warnings[0].where.find("take02.eaf (annotation b2)"), std::string::npos);

  // The index built from the corpus answers the co-occurrence query.
  const auto idx = build_index(*c);
  ASSERT_TRUE(idx.has_value()) << idx.error().to_string();
  EXPECT_EQ(idx->gloss_count(), 3u);
  EXPECT_EQ(idx->find("BONJOUR").size(), 2u);
  const std::string_view q[] = {"MERCI", "POINT"};
  const auto both = idx->all_of(q);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].sequence, 0u);
  EXPECT_EQ(idx->field_value(both[1], "grammatical"), "question");
}

TEST(Corpus, PartsFollowTheFirstMatchingPattern) {
  const auto c = load_corpus(tiny_manifest());
  ASSERT_TRUE(c.has_value()) << c.error().to_string();
  const Skeleton& s = c->skeleton;
  auto part = [&](std::string_view joint) {
    const int j = s.find(joint);
    EXPECT_GE(j, 0) << joint;
    return j >= 0 ? s.parts[j] : BodyPart::Count;
  };
  EXPECT_EQ(part("Hips"), BodyPart::LowerBody);
  EXPECT_EQ(part("RightUpLeg"), BodyPart::LowerBody);  // "*UpLeg" comes before "Right*"
  EXPECT_EQ(part("Spine1"), BodyPart::Spine);
  EXPECT_EQ(part("Neck"), BodyPart::Head);
  EXPECT_EQ(part("RightShoulder"), BodyPart::RightUpper);
  EXPECT_EQ(part("RightHand"), BodyPart::RightUpper);  // "RightHand?*" needs one more character
  EXPECT_EQ(part("RightHandIndex1"), BodyPart::RightFingers);
  EXPECT_EQ(part("LeftHandIndex1"), BodyPart::LeftFingers);
  EXPECT_EQ(part("LeftForeArm"), BodyPart::LeftUpper);
  for (const Take& t : c->takes) EXPECT_EQ(t.motion.skeleton.parts, s.parts);
}

TEST(Corpus, UnmatchedJointsAreAllNamed) {
  Manifest m = tiny_manifest();
  m.joint_rules = {{"Right*", BodyPart::RightUpper, {}}, {"Hips", BodyPart::LowerBody, {}}};
  Skeleton s;
  s.names = {"Hips", "Spine", "RightArm", "Head"};
  const auto r = assign_parts(s, m);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
  EXPECT_NE(r.error().message.find("2 joint(s) match no [[parts]] pattern: 'Spine', 'Head'"),
            std::string::npos)
      << r.error().message;
  EXPECT_TRUE(r.error().where.ends_with("corpus.toml"));
}

// Writes `text` as corpus.toml in a fresh folder under the test's temporary directory.
std::filesystem::path write_manifest(std::string_view name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("signcom_corpus_" + std::string(name));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "corpus.toml") << text;
  return dir / "corpus.toml";
}

std::string manifest_text(const std::string& takes, const std::string& extra_tiers = "") {
  return "[corpus]\nname = \"t\"\nrate = 100\n" + takes +
         "[[parts]]\npart = \"Spine\"\njoints = [\"*\"]\n"
         "[[tiers.gloss]]\ntier = \"RH-gloss\"\nparts = [\"RightUpper\"]\n" +
         extra_tiers;
}

std::string take(std::string_view name, std::string_view bvh, std::string_view eaf,
                 std::string_view extra = "") {
  return "[[take]]\nname = \"" + std::string(name) + "\"\nbvh = \"" + (kDir / bvh).string() + "\"\neaf = \"" +
         (kDir / eaf).string() + "\"\n" + std::string(extra);
}

TEST(Corpus, DifferentHierarchyNamesTakeAndJoint) {
  // A copy of take02.bvh with one joint renamed.
  std::ifstream in(kDir / "take02.bvh");
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("JOINT Neck"), 10, "JOINT Nape");
  const auto dir = std::filesystem::temp_directory_path() / "signcom_corpus_hier";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "other.bvh") << text;
  const std::string takes = take("a", "take01.bvh", "take01.eaf") +
                            "[[take]]\nname = \"b\"\nbvh = \"other.bvh\"\neaf = \"" +
                            (kDir / "take02.eaf").string() + "\"\n";
  std::ofstream(dir / "corpus.toml") << manifest_text(takes);
  const auto m = load_manifest(dir / "corpus.toml");
  ASSERT_TRUE(m.has_value()) << m.error().to_string();
  const auto c = load_corpus(*m);
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().code, ErrorCode::mismatch);
  EXPECT_NE(c.error().message.find("take 'b'"), std::string::npos) << c.error().message;
  EXPECT_NE(c.error().message.find("is 'Nape', expected 'Neck'"), std::string::npos) << c.error().message;
  EXPECT_TRUE(c.error().where.ends_with("other.bvh"));
}

TEST(Corpus, WrongRateIsAMismatch) {
  auto text = manifest_text(take("a", "take01.bvh", "take01.eaf"));
  text.replace(text.find("rate = 100"), 10, "rate = 120");
  const auto m = load_manifest(write_manifest("rate", text));
  ASSERT_TRUE(m.has_value()) << m.error().to_string();
  const auto c = load_corpus(*m);
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().code, ErrorCode::mismatch);
  EXPECT_NE(c.error().message.find("[corpus] rate"), std::string::npos);
}

TEST(Corpus, MissingTierIsNamed) {
  const auto m = load_manifest(
      write_manifest("tier", manifest_text(take("a", "take01.bvh", "take01.eaf"),
                                           "[[tiers.field]]\ntier = \"Mouthing\"\nfield = \"mouthing\"\n")));
  ASSERT_TRUE(m.has_value()) << m.error().to_string();
  const auto c = load_corpus(*m);
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().code, ErrorCode::not_found);
  EXPECT_NE(c.error().message.find("no tier 'Mouthing' (named at "), std::string::npos) << c.error().message;
  EXPECT_NE(c.error().message.find("corpus.toml:14:1"), std::string::npos) << c.error().message;
  EXPECT_NE(c.error().message.find("'RH-gloss', 'LH-gloss'"), std::string::npos) << c.error().message;
}

TEST(Corpus, MissingFilePassesTheImporterError) {
  const auto m = load_manifest(write_manifest("missing", manifest_text(take("a", "nope.bvh", "take01.eaf"))));
  ASSERT_TRUE(m.has_value());
  const auto c = load_corpus(*m);
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().code, ErrorCode::io);
}

TEST(Corpus, FaceMarkersMapOntoTheBvhGrid) {
  // Eb015pi.c3d (c3d.org sample, 50 Hz; labels as the python c3d 0.5 reader lists them) stands in
  // for a face capture: markers "RFT*" are the face markers, "RFT1" the reference.
  const std::string c3d = (std::filesystem::path(SIGNCOM_TEST_DATA) / "c3d" / "Eb015pi.c3d").string();
  auto text =
      manifest_text(take("a", "take01.bvh", "take01.eaf", "c3d = \"" + c3d + "\"\nc3d_offset = 0.2\n"));
  text += "[[parts]]\npart = \"Face\"\nmarkers = [\"RFT*\"]\n[face]\nreference_marker = \"RFT1\"\n";
  const auto m = load_manifest(write_manifest("c3d", text));
  ASSERT_TRUE(m.has_value()) << m.error().to_string();
  const auto c = load_corpus(*m);
  ASSERT_TRUE(c.has_value()) << c.error().to_string();
  const Take& t = c->takes[0];
  ASSERT_TRUE(t.markers.has_value());
  EXPECT_EQ(t.markers->rate, 50.0);
  ASSERT_EQ(t.face_markers.size(), 3u);  // RFT1..RFT3
  EXPECT_EQ(t.markers->labels[t.face_markers[0]], "RFT1");
  EXPECT_DOUBLE_EQ(t.marker_first_frame, 20.0);  // 0.2 s at 100 Hz
  EXPECT_DOUBLE_EQ(t.marker_frame_step, 2.0);    // 100 Hz BVH / 50 Hz C3D
  EXPECT_FALSE(c->warnings.empty());             // the other markers are not face markers

  auto bad = text;
  bad.replace(bad.find("reference_marker = \"RFT1\""), 25, "reference_marker = \"Nose\"");
  const auto m2 = load_manifest(write_manifest("c3d_ref", bad));
  ASSERT_TRUE(m2.has_value()) << m2.error().to_string();
  const auto c2 = load_corpus(*m2);
  ASSERT_FALSE(c2.has_value());
  EXPECT_EQ(c2.error().code, ErrorCode::not_found);
  EXPECT_NE(c2.error().message.find("no face marker 'Nose'"), std::string::npos) << c2.error().message;
}

TEST(Corpus, GlossesCutTheirAnnotationsOutOfTheTake) {
  // take01: RH BONJOUR [10, 40), MERCI [50, 90). With glosses = ["MERCI"], only MERCI is packed, as a
  // sequence of its own holding exactly those frames, and the face markers still line up.
  const std::string c3d = (std::filesystem::path(SIGNCOM_TEST_DATA) / "c3d" / "Eb015pi.c3d").string();
  auto text =
      manifest_text(take("a", "take01.bvh", "take01.eaf", "c3d = \"" + c3d + "\"\nc3d_offset = 0.2\n") +
                    take("b", "take02.bvh", "take02.eaf", "eaf_offset = 0.1\nglosses = [\"MERCI\"]\n"));
  text.replace(text.find("name = \"a\"\n"), 11, "name = \"a\"\nglosses = [\"MERCI\"]\n");
  text += "[[parts]]\npart = \"Face\"\nmarkers = [\"RFT*\"]\n[face]\nreference_marker = \"RFT1\"\n";
  const auto whole = load_corpus(*load_manifest(write_manifest("cut_whole", [&] {
    auto t = text;
    t.erase(t.find("glosses = [\"MERCI\"]\n"), 20);
    return t;
  }())));
  ASSERT_TRUE(whole.has_value()) << whole.error().to_string();
  const auto m = load_manifest(write_manifest("cut", text));
  ASSERT_TRUE(m.has_value()) << m.error().to_string();
  const auto c = load_corpus(*m);
  ASSERT_TRUE(c.has_value()) << c.error().to_string();
  ASSERT_EQ(c->takes.size(), 2u);
  EXPECT_EQ(c->takes[0].name, "a/MERCI");
  EXPECT_EQ(c->takes[1].name, "b/MERCI");
  ASSERT_EQ(c->entries.size(), 2u);
  for (std::uint32_t s = 0; s < 2; ++s) {
    EXPECT_EQ(c->entries[s].gloss, "MERCI");
    EXPECT_EQ(c->entries[s].sequence, s);
    EXPECT_EQ(c->entries[s].frame_in, 0u);
    EXPECT_EQ(c->entries[s].frame_out, c->takes[s].motion.frame_count);
  }
  const Take& cut = c->takes[0];
  const Take& src = whole->takes[0];
  ASSERT_EQ(cut.motion.frame_count, 40u);
  EXPECT_EQ(c->takes[1].motion.frame_count, 10u);  // [40, 55) clamped to take02's 50 frames
  for (std::uint32_t f = 0; f < 40; f += 13)
    for (std::size_t j = 0; j < cut.motion.joint_count(); ++j) {
      EXPECT_EQ(cut.motion.frame_rotations(f)[j], src.motion.frame_rotations(50 + f)[j]);
      EXPECT_EQ(cut.motion.frame_translations(f)[j], src.motion.frame_translations(50 + f)[j]);
    }
  // Marker frame k of the cut lies at cut frame first + k * step; the same instant as in the take.
  ASSERT_TRUE(cut.markers.has_value());
  EXPECT_EQ(cut.face_markers, src.face_markers);
  EXPECT_LT(cut.markers->frame_count, src.markers->frame_count);
  for (std::uint32_t k = 0; k < cut.markers->frame_count; ++k) {
    const double t = cut.marker_first_frame + k * cut.marker_frame_step + 50.0;
    const double ks = (t - src.marker_first_frame) / src.marker_frame_step;
    ASSERT_DOUBLE_EQ(ks, std::round(ks));
    const auto sk = static_cast<std::size_t>(ks);
    const std::size_t n = src.markers->marker_count();
    EXPECT_EQ(cut.markers->positions[k * n + 3], src.markers->positions[sk * n + 3]);
  }
  // The cut covers the sign: its first and last frames have markers on both sides.
  EXPECT_LE(cut.marker_first_frame, 0.0);
  EXPECT_GE(cut.marker_first_frame + (cut.markers->frame_count - 1) * cut.marker_frame_step, 39.0);

  // A gloss the take does not annotate is named with the manifest line.
  auto bad = text;
  bad.replace(bad.find("glosses = [\"MERCI\"]"), 19, "glosses = [\"MERCY\"]");
  const auto c2 = load_corpus(*load_manifest(write_manifest("cut_bad", bad)));
  ASSERT_FALSE(c2.has_value());
  EXPECT_EQ(c2.error().code, ErrorCode::not_found);
  EXPECT_NE(c2.error().message.find("take 'a' has no annotation 'MERCY'"), std::string::npos)
      << c2.error().message;
  EXPECT_NE(c2.error().where.find("corpus.toml:"), std::string::npos) << c2.error().where;
}

TEST(Corpus, PackFalseTakesOnlyTrainTheFace) {
  // take02 with pack = false: read (markers and face_weights kept for the face model) but neither
  // packed nor indexed, so take01 stays sequence 0 and its entries are the only ones.
  const std::string c3d = (std::filesystem::path(SIGNCOM_TEST_DATA) / "c3d" / "Eb015pi.c3d").string();
  const std::string weights = (kDir / "take02.eaf").string();  // a path only: load_corpus does not read it
  auto text =
      manifest_text(take("a", "take01.bvh", "take01.eaf") +
                    take("train", "take02.bvh", "take02.eaf",
                         "c3d = \"" + c3d + "\"\nface_weights = \"" + weights + "\"\npack = false\n"));
  text += "[[parts]]\npart = \"Face\"\nmarkers = [\"RFT*\"]\n[face]\nreference_marker = \"RFT1\"\n";
  const auto c = load_corpus(*load_manifest(write_manifest("train_only", text)));
  ASSERT_TRUE(c.has_value()) << c.error().to_string();
  ASSERT_EQ(c->takes.size(), 1u);
  EXPECT_EQ(c->takes[0].name, "a");
  ASSERT_EQ(c->training_takes.size(), 1u);
  EXPECT_EQ(c->training_takes[0].name, "train");
  EXPECT_TRUE(c->training_takes[0].markers.has_value());
  EXPECT_FALSE(c->training_takes[0].face_weights.empty());
  for (const auto& e : c->entries) EXPECT_EQ(e.sequence, 0u) << e.gloss;

  // Without face_weights there is nothing to train: an error naming the take's line.
  auto bad = text;
  bad.erase(bad.find("face_weights = "), std::string("face_weights = \"\"\n").size() + weights.size());
  const auto c2 = load_corpus(*load_manifest(write_manifest("train_only_bad", bad)));
  ASSERT_FALSE(c2.has_value());
  EXPECT_EQ(c2.error().code, ErrorCode::bad_value);
  EXPECT_NE(c2.error().message.find("take 'train' has pack = false but no face_weights"), std::string::npos)
      << c2.error().message;
  EXPECT_NE(c2.error().where.find("corpus.toml:"), std::string::npos) << c2.error().where;
}

// ---- index_entries on hand-built EAF data (no file).

import::EafFile eaf_with(std::vector<import::EafTier> tiers){import::EafFile f;
f.tiers = std::move(tiers);
return f;
}  // namespace

import::EafAnnotation ann(std::string id, std::int64_t s, std::int64_t e, std::string v,
                          std::string ref = ""){import::EafAnnotation a;
a.id = std::move(id);
a.start_ms = s;
a.end_ms = e;
a.value = std::move(v);
a.is_ref = !ref.empty();
a.ref = std::move(ref);
return a;
}  // namespace signcom::corpus

Manifest two_tier_manifest() {
  Manifest m;
  m.path = "corpus.toml";
  m.gloss_tiers = {{"RH", kRight, {3, 1}}, {"LH", kLeft, {6, 1}}};
  return m;
}

TEST(IndexEntries, RoundsToTheNearestFrameAndKeepsOneFrame) {
  const Manifest m = two_tier_manifest();
  const auto eaf = eaf_with(
      {{"RH", "", "", "", {ann("a", 14, 16, "A"), ann("b", 1234, 1236, "B")}}, {"LH", "", "", "", {}}});
  std::vector<Error> warnings;
  const auto e = index_entries(eaf, "x.eaf", m, 7, 0.0, 0.01, 200, warnings);
  ASSERT_TRUE(e.has_value()) << e.error().to_string();
  ASSERT_EQ(e->size(), 2u);
  EXPECT_EQ((*e)[0].frame_in, 1u);     // 1.4 -> 1
  EXPECT_EQ((*e)[0].frame_out, 2u);    // 1.6 -> 2
  EXPECT_EQ((*e)[1].frame_in, 123u);   // 123.4 -> 123
  EXPECT_EQ((*e)[1].frame_out, 124u);  // 123.6 -> 124
  EXPECT_EQ((*e)[1].sequence, 7u);
  EXPECT_TRUE(warnings.empty());

  const auto tiny = eaf_with({{"RH", "", "", "", {ann("a", 100, 101, "A")}}, {"LH", "", "", "", {}}});
  const auto e2 = index_entries(tiny, "x.eaf", m, 0, 0.0, 0.01, 200, warnings);
  ASSERT_TRUE(e2.has_value());
  EXPECT_EQ((*e2)[0].frame_in, 10u);
  EXPECT_EQ((*e2)[0].frame_out, 11u);
}

TEST(IndexEntries, WhollyOutsideIsAnError) {
  const Manifest m = two_tier_manifest();
  const auto eaf = eaf_with({{"RH", "", "", "", {ann("a9", 3000, 3500, "LATE")}}, {"LH", "", "", "", {}}});
  std::vector<Error> warnings;
  const auto e = index_entries(eaf, "x.eaf", m, 0, 0.0, 0.01, 200, warnings);
  ASSERT_FALSE(e.has_value());
  EXPECT_EQ(e.error().code, ErrorCode::out_of_bounds);
  EXPECT_EQ(e.error().where, "x.eaf (annotation a9)");
  EXPECT_NE(e.error().message.find("'LATE' on tier 'RH' covers frames [300, 350)"), std::string::npos);

  // A negative offset pushes the start before frame 0: clamped, warned.
  const auto early = eaf_with({{"RH", "", "", "", {ann("a1", 0, 500, "EARLY")}}, {"LH", "", "", "", {}}});
  const auto e2 = index_entries(early, "x.eaf", m, 0, -0.2, 0.01, 200, warnings);
  ASSERT_TRUE(e2.has_value());
  EXPECT_EQ((*e2)[0].frame_in, 0u);
  EXPECT_EQ((*e2)[0].frame_out, 30u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].message.find("clamped"), std::string::npos);
}

TEST(IndexEntries, EmptyGlossesAreSkippedWithAWarning) {
  const Manifest m = two_tier_manifest();
  const auto eaf =
      eaf_with({{"RH", "", "", "", {ann("a", 0, 100, ""), ann("b", 100, 200, "B")}}, {"LH", "", "", "", {}}});
  std::vector<Error> warnings;
  const auto e = index_entries(eaf, "x.eaf", m, 0, 0.0, 0.01, 200, warnings);
  ASSERT_TRUE(e.has_value());
  ASSERT_EQ(e->size(), 1u);
  EXPECT_EQ((*e)[0].gloss, "B");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].where, "x.eaf (annotation a)");
}

TEST(IndexEntries, FieldsAttachByReferenceThenByOverlap) {
  Manifest m = two_tier_manifest();
  m.field_tiers = {
      {"phon", "phonetic", "", {}}, {"mouth", "mouthing", "LH", {}}, {"gram", "grammatical", "", {}}};
  const auto eaf = eaf_with({
      {"RH", "", "", "", {ann("r1", 0, 400, "X"), ann("r2", 500, 900, "Y")}},
      {"LH", "", "", "", {ann("l1", 300, 700, "Z")}},
      // A chain: phon -> sub -> RH (the reference passes an intermediate tier).
      {"sub", "", "RH", "", {ann("s1", 500, 900, "sub-of-Y", "r2")}},
      {"phon", "", "sub", "", {ann("p1", 500, 900, "hand-5", "s1")}},
      // Alignable on a restricted tier: only LH's l1, though it overlaps r1 too.
      {"mouth", "", "", "", {ann("m1", 350, 380, "o")}},
      // Alignable, unrestricted: every overlapping gloss; one that overlaps nothing is dropped.
      {"gram", "", "", "", {ann("g1", 390, 510, "neg"), ann("g2", 950, 990, "lost")}},
  });
  std::vector<Error> warnings;
  const auto e = index_entries(eaf, "x.eaf", m, 0, 0.0, 0.01, 200, warnings);
  ASSERT_TRUE(e.has_value()) << e.error().to_string();
  ASSERT_EQ(e->size(), 3u);
  const auto& x = (*e)[0];
  const auto& y = (*e)[1];
  const auto& z = (*e)[2];
  EXPECT_EQ(x.gloss, "X");
  EXPECT_EQ(field(x, "phonetic"), "");
  EXPECT_EQ(field(x, "mouthing"), "");
  EXPECT_EQ(field(x, "grammatical"), "neg");
  EXPECT_EQ(field(y, "phonetic"), "hand-5");
  EXPECT_EQ(field(y, "grammatical"), "neg");
  EXPECT_EQ(z.gloss, "Z");
  EXPECT_EQ(field(z, "mouthing"), "o");
  EXPECT_EQ(field(z, "grammatical"), "neg");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].where, "x.eaf (annotation g2)");
}

}  // namespace
}  // namespace signcom::corpus

namespace signcom::corpus {
namespace {

// A [[lexicon]] of real signs (assets/lexicon/sgg): each index.csv row becomes one solved take with
// one index entry; a row naming a missing file is an error naming the CSV line; the language filter
// and the exclude list drop rows.
class Lexicon : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("signcom-lexicon-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_ / "signs");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  Result<Corpus> load(const std::string& csv, const std::string& extra = "") {
    const std::filesystem::path src(SIGNCOM_SOURCE_DIR);
    std::ofstream(dir_ / "signs" / "index.csv") << csv;
    std::ofstream(dir_ / "corpus.toml")
        << "[corpus]\nname = \"lex\"\nrate = 100.0\nskeleton = \""
        << (src / "assets/corpus/take01.bvh").string() << "\"\n[[lexicon]]\ndir = \"signs\"\n"
        << extra
        << "[[parts]]\npart = \"RightFingers\"\njoints = [\"RightHand?*\"]\n"
           "[[parts]]\npart = \"RightUpper\"\njoints = [\"Right*\"]\n"
           "[[parts]]\npart = \"LeftFingers\"\njoints = [\"LeftHand?*\"]\n"
           "[[parts]]\npart = \"LeftUpper\"\njoints = [\"Left*\"]\n"
           "[[parts]]\npart = \"Spine\"\njoints = [\"*\"]\n"
           "[[parts]]\npart = \"Face\"\nmarkers = [\"*\"]\n";
    auto m = load_manifest(dir_ / "corpus.toml");
    if (!m) return std::unexpected(m.error());
    return load_corpus(*m);
  }
  std::string row(const char* file, const char* lang, const char* gloss, const char* range = "0,0") {
    const std::filesystem::path p = std::filesystem::path(SIGNCOM_SOURCE_DIR) / "assets/lexicon/sgg" / file;
    return p.string() + ",de," + lang + "," + range + "," + gloss + "-word," + gloss + ",0\n";
  }
  std::filesystem::path dir_;
};

constexpr const char* kHeader = "path,spoken_language,signed_language,start,end,words,glosses,priority\n";

TEST_F(Lexicon, RowsBecomeSolvedTakesWithOneEntryEach) {
  auto c = load(std::string(kHeader) + row("essen.pose", "sgg", "ESSEN") +
                    row("pizza.pose", "sgg", "PIZZA", "200,1000") + row("kinder.pose", "ase", "KINDER"),
                "signed_language = \"sgg\"\n");
  ASSERT_TRUE(c.has_value()) << c.error().to_string();
  ASSERT_EQ(c->takes.size(), 2u);
  EXPECT_EQ(c->takes[0].name, "signs/ESSEN");
  ASSERT_TRUE(c->takes[0].fit.has_value());
  EXPECT_GT(c->takes[0].fit->upper_arm.count, 0u);
  EXPECT_EQ(c->takes[0].motion.frame_count, c->takes[0].fit->frames);
  ASSERT_TRUE(c->takes[0].markers.has_value());  // face markers from the face landmarks
  ASSERT_EQ(c->entries.size(), 2u);
  const index::IndexEntry* essen = find_entry(*c, "ESSEN", 0);
  ASSERT_NE(essen, nullptr);
  EXPECT_EQ(essen->frame_in, 0u);
  EXPECT_EQ(essen->frame_out, c->takes[0].motion.frame_count);
  EXPECT_EQ(field(*essen, "words"), "ESSEN-word");
  const index::IndexEntry* pizza = find_entry(*c, "PIZZA", 1);
  ASSERT_NE(pizza, nullptr);
  EXPECT_EQ(pizza->frame_in, 20u);
  EXPECT_EQ(pizza->frame_out, 100u);
}

TEST_F(Lexicon, ExcludeDropsGlosses) {
  auto c = load(std::string(kHeader) + row("essen.pose", "sgg", "ESSEN") + row("pizza.pose", "sgg", "PIZZA"),
                "exclude = [\"PIZZA\"]\n");
  ASSERT_TRUE(c.has_value()) << c.error().to_string();
  ASSERT_EQ(c->takes.size(), 1u);
  EXPECT_EQ(c->entries[0].gloss, "ESSEN");
}

TEST_F(Lexicon, MissingFileNamesTheCsvLine) {
  auto c = load(std::string(kHeader) + row("essen.pose", "sgg", "ESSEN") + "nowhere.pose,de,sgg,0,0,x,X,0\n");
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().code, ErrorCode::not_found);
  EXPECT_NE(c.error().where.find("index.csv:3"), std::string::npos) << c.error().to_string();
}

TEST_F(Lexicon, BadNumberNamesTheCsvLine) {
  auto c = load(std::string(kHeader) + row("essen.pose", "sgg", "ESSEN", "abc,0"));
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().code, ErrorCode::bad_value);
  EXPECT_NE(c.error().where.find("index.csv:2"), std::string::npos) << c.error().to_string();
}

}  // namespace
}  // namespace signcom::corpus
