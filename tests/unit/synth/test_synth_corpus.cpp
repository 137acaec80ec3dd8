// The sample corpus generator: its files load in the project's importers with the expected shape
// (joints, rate, markers, tiers), every gloss of the vocabulary appears at least twice in
// different takes and sentences, capture artefacts are present, and the output is deterministic.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "signcom/import/bvh.h"
#include "signcom/import/c3d.h"
#include "signcom/import/eaf.h"
#include "signcom/synth/corpus.h"
#include "signcom/synth/skeleton.h"

namespace fs = std::filesystem;

namespace {

const fs::path kSigns = fs::path(SIGNCOM_SOURCE_DIR) / "assets/synth/signs.toml";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("signcom_test_synth_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The full corpus, generated once for all tests of this program.
struct Generated {
  fs::path dir;
  signcom::synth::SynthCorpusReport report;
};

const Generated& full_corpus() {
  static const Generated g = [] {
    Generated out;
    out.dir = temp_dir("full");
    signcom::synth::SynthCorpusOptions o;
    o.seed = 1;
    o.signs_file = kSigns;
    auto r = signcom::synth::write_sample_corpus(out.dir, o);
    EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().to_string());
    if (r) out.report = *r;
    return out;
  }();
  return g;
}

// The sign file with its takes replaced by one short take (for the determinism test).
fs::path small_signs_file(const fs::path& dir) {
  std::string text = slurp(kSigns);
  text = text.substr(0, text.find("[face_training]"));
  text += "[face_training]\nseconds = 2.0\n";
  text +=
      "[[takes]]\nname = \"mini\"\nutterances = [\"MOI DEMANDER AMI : TOI VOULOIR QUOI ?\", \"NOM #ZOE "
      ".\"]\n";
  const fs::path p = dir / "signs_small.toml";
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

}  // namespace

TEST(SynthSkeleton, HasTheDocumentedJoints) {
  const signcom::Skeleton sk = signcom::synth::make_signer_skeleton();
  EXPECT_TRUE(sk.is_valid());
  EXPECT_GE(sk.joint_count(), 60u);
  for (const char* n : {"Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "LeftEye", "RightEye",
                        "RightShoulder", "RightForeArm", "RightHandThumb3", "RightHandIndex3",
                        "RightHandPinky0", "LeftHandRing3", "LeftToeBase"})
    EXPECT_GE(sk.find(n), 0) << n;
  EXPECT_EQ(sk.parts[static_cast<std::size_t>(sk.find("RightHandIndex2"))], signcom::BodyPart::RightFingers);
  EXPECT_EQ(sk.parts[static_cast<std::size_t>(sk.find("LeftForeArm"))], signcom::BodyPart::LeftUpper);
}

TEST(SynthCorpus, TakesLoadInTheImporters) {
  const Generated& g = full_corpus();
  ASSERT_GE(g.report.takes.size(), 4u);  // three signing takes and the face-training take
  const signcom::Skeleton ref = signcom::synth::make_signer_skeleton();
  for (const auto& take : g.report.takes) {
    SCOPED_TRACE(take.name);
    auto bvh = signcom::import::read_bvh_file(g.dir / (take.name + ".bvh"), {.allow_truncated = false});
    ASSERT_TRUE(bvh.has_value()) << bvh.error().to_string();
    EXPECT_GE(bvh->motion.joint_count(), 60u);
    EXPECT_NEAR(bvh->motion.frame_time, 0.01, 1e-9);
    EXPECT_EQ(bvh->motion.frame_count, take.frames);
    EXPECT_TRUE(bvh->motion.skeleton.same_hierarchy(ref, 1e-3f));
    for (const auto& ch : bvh->channels) {
      ASSERT_GE(ch.size(), 3u);
      EXPECT_EQ(ch[ch.size() - 3], signcom::import::BvhChannel::Zrotation);
      EXPECT_EQ(ch[ch.size() - 2], signcom::import::BvhChannel::Xrotation);
      EXPECT_EQ(ch[ch.size() - 1], signcom::import::BvhChannel::Yrotation);
    }

    auto c3d = signcom::import::read_c3d_file(g.dir / (take.name + ".c3d"));
    ASSERT_TRUE(c3d.has_value()) << c3d.error().to_string();
    EXPECT_EQ(c3d->markers.marker_count(), 43u);
    EXPECT_EQ(c3d->markers.labels.front(), "UpperNose");
    EXPECT_DOUBLE_EQ(c3d->markers.rate, 100.0);
    EXPECT_EQ(c3d->markers.frame_count, take.frames);
    EXPECT_FALSE(c3d->real_storage);
    std::size_t invalid = 0;
    for (auto v : c3d->markers.valid) invalid += v == 0 ? 1u : 0u;
    EXPECT_EQ(invalid, take.dropouts);
    EXPECT_GT(take.dropouts, 0u);
    EXPECT_GT(take.swaps, 0u);

    auto eaf = signcom::import::read_eaf_file(g.dir / (take.name + ".eaf"));
    ASSERT_TRUE(eaf.has_value()) << eaf.error().to_string();
    EXPECT_EQ(eaf->version, "3.0");
    for (const char* tier : {"RH-gloss", "LH-gloss", "Face", "Gaze", "Phonetic", "GramClass", "Sentence"})
      EXPECT_NE(eaf->find_tier(tier), nullptr) << tier;
    const auto* rh = eaf->find_tier("RH-gloss");
    const auto* gc = eaf->find_tier("GramClass");
    ASSERT_NE(rh, nullptr);
    ASSERT_NE(gc, nullptr);
    EXPECT_EQ(rh->annotations.size(), take.annotations);
    EXPECT_EQ(gc->annotations.size(), rh->annotations.size());
    EXPECT_EQ(gc->parent, "RH-gloss");
    for (const auto& a : gc->annotations) EXPECT_TRUE(a.is_ref);
    EXPECT_TRUE(std::filesystem::exists(g.dir / (take.name + "_weights.csv")));
  }
  EXPECT_TRUE(fs::exists(g.dir / "corpus.toml"));
}

TEST(SynthCorpus, EveryGlossTwiceInDifferentTakesAndSentences) {
  const Generated& g = full_corpus();
  std::map<std::string, std::set<std::string>> takes_of, sentences_of;
  for (const auto& take : g.report.takes) {
    auto eaf = signcom::import::read_eaf_file(g.dir / (take.name + ".eaf"));
    ASSERT_TRUE(eaf.has_value());
    const auto* rh = eaf->find_tier("RH-gloss");
    const auto* sent = eaf->find_tier("Sentence");
    ASSERT_TRUE(rh != nullptr && sent != nullptr);
    for (const auto& a : rh->annotations) {
      takes_of[a.value].insert(take.name);
      for (const auto& s : sent->annotations)
        if (s.start_ms <= a.start_ms && a.end_ms <= s.end_ms)
          sentences_of[a.value].insert(take.name + ":" + s.value);
    }
  }
  // The vocabulary: 40+ glosses and the 26 letters, all of which the sign file describes.
  EXPECT_GE(takes_of.size(), 40u + 26u);
  for (char c = 'A'; c <= 'Z'; ++c) EXPECT_TRUE(takes_of.contains(std::string(1, c))) << c;
  for (const char* gl :
       {"MOI",        "AMI",      "DEMANDER", "VOULOIR", "QUOI",     "AIMER", "JUS-ORANGE", "SUGGERER",
        "CUBA-LIBRE", "COCKTAIL", "INVITER",  "FETE",    "PREPARER", "BOIRE", "SALADE",     "TOI",
        "BONJOUR",    "MERCI",    "OUI",      "NON",     "GRAND",    "PETIT"})
    EXPECT_TRUE(takes_of.contains(gl)) << gl;
  for (const auto& [gloss, takes] : takes_of) {
    EXPECT_GE(takes.size(), 2u) << gloss;
    EXPECT_GE(sentences_of[gloss].size(), 2u) << gloss;
    EXPECT_GE(g.report.gloss_instances.at(gloss), 2u) << gloss;
  }
}

// The arm IK reaches the sign's location: in the middle of every fingerspelled letter (a hold in
// fingerspelling space) the right wrist, computed by forward kinematics from the BVH as read back,
// is within a few centimetres of the "spell" location of assets/synth/signs.toml.
TEST(SynthCorpus, RightWristReachesFingerspellingSpace) {
  const Generated& g = full_corpus();
  const glm::vec3 spell(-18.0f, 128.0f, 30.0f);  // [locations] spell
  auto bvh = signcom::import::read_bvh_file(g.dir / "take01.bvh");
  auto eaf = signcom::import::read_eaf_file(g.dir / "take01.eaf");
  ASSERT_TRUE(bvh && eaf);
  const signcom::Motion& mo = bvh->motion;
  const int hand = mo.skeleton.find("RightHand");
  ASSERT_GE(hand, 0);
  std::vector<glm::vec3> pos(mo.joint_count() + mo.skeleton.end_sites.size());
  int letters = 0;
  for (const auto& a : eaf->find_tier("RH-gloss")->annotations) {
    if (a.value.size() != 1 || a.value == "J" || a.value == "Z") continue;  // J and Z move
    const auto f = static_cast<std::uint32_t>((a.start_ms + a.end_ms) / 20);
    ASSERT_LT(f, mo.frame_count);
    signcom::model_space_positions(mo.skeleton, mo.frame_rotations(f), mo.frame_translations(f), pos);
    EXPECT_LT(glm::length(pos[static_cast<std::size_t>(hand)] - spell), 4.0f)
        << a.value << " at " << a.start_ms << " ms";
    ++letters;
  }
  EXPECT_GE(letters, 20);
}

namespace {

// Per-column maxima of a weights CSV (`frame,time,<names>`); `names` receives the header's names.
std::vector<float> weights_csv_max(const fs::path& p, std::vector<std::string>& names) {
  std::istringstream in(slurp(p));
  std::string line;
  std::vector<float> mx;
  names.clear();
  if (!std::getline(in, line)) return mx;
  std::istringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');) names.push_back(cell);
  if (names.size() < 2) return mx;
  names.erase(names.begin(), names.begin() + 2);
  mx.assign(names.size(), 0.0f);
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    for (std::size_t c = 0; std::getline(row, cell, ','); ++c)
      if (c >= 2 && c - 2 < mx.size()) mx[c - 2] = std::max(mx[c - 2], std::strtof(cell.c_str(), nullptr));
  }
  return mx;
}

}  // namespace

// Every blendshape a signing take uses above 0.2 reaches 0.5 in the face-training take (its
// weights are the face model's only ground truth), and the solo pass brings all 52 to 0.6.
TEST(SynthCorpus, FaceTrainingCoversTheSigningTakesBlendshapes) {
  const Generated& g = full_corpus();
  std::vector<std::string> names;
  const std::vector<float> training = weights_csv_max(g.dir / "face_training_weights.csv", names);
  ASSERT_EQ(training.size(), 52u);
  for (std::size_t i = 0; i < training.size(); ++i) EXPECT_GE(training[i], 0.6f) << names[i];
  std::size_t signing = 0;
  for (const auto& take : g.report.takes) {
    if (take.name == "face_training") continue;
    ++signing;
    std::vector<std::string> take_names;
    const std::vector<float> used = weights_csv_max(g.dir / (take.name + "_weights.csv"), take_names);
    ASSERT_EQ(take_names, names) << take.name;
    for (std::size_t i = 0; i < used.size(); ++i) {
      if (used[i] > 0.2f) {
        EXPECT_GE(training[i], 0.5f) << take.name << " uses " << names[i] << " at " << used[i];
      }
    }
  }
  EXPECT_EQ(signing, 3u);
}

TEST(SynthCorpus, SameSeedGivesByteIdenticalFiles) {
  const fs::path a = temp_dir("det_a"), b = temp_dir("det_b"), c = temp_dir("det_c");
  signcom::synth::SynthCorpusOptions o;
  o.signs_file = small_signs_file(a);
  o.seed = 42;
  auto ra = signcom::synth::write_sample_corpus(a / "out", o);
  auto rb = signcom::synth::write_sample_corpus(b / "out", o);
  o.seed = 43;
  auto rc = signcom::synth::write_sample_corpus(c / "out", o);
  ASSERT_TRUE(ra && rb && rc);
  ASSERT_EQ(ra->files.size(), rb->files.size());
  bool any_differs_with_other_seed = false;
  for (std::size_t i = 0; i < ra->files.size(); ++i) {
    const fs::path rel = fs::relative(ra->files[i], a / "out");
    EXPECT_EQ(slurp(ra->files[i]), slurp(b / "out" / rel)) << rel;
    if (rel.extension() == ".bvh" && slurp(ra->files[i]) != slurp(c / "out" / rel))
      any_differs_with_other_seed = true;
  }
  EXPECT_TRUE(any_differs_with_other_seed);
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove_all(c);
}

TEST(SynthCorpus, BadSignFileIsAnError) {
  const fs::path d = temp_dir("bad");
  std::ofstream(d / "bad.toml") << "[locations]\nrest = [1, 2]\n[handshapes]\n[expressions]\n[signs]\n";
  signcom::synth::SynthCorpusOptions o;
  o.signs_file = d / "bad.toml";
  auto r = signcom::synth::write_sample_corpus(d / "out", o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, signcom::ErrorCode::bad_value);
  o.signs_file = d / "missing.toml";
  r = signcom::synth::write_sample_corpus(d / "out", o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, signcom::ErrorCode::not_found);
  // A take script with an unknown modifier or an unknown gloss.
  std::string text = slurp(kSigns);
  text = text.substr(0, text.find("[[takes]]"));
  std::ofstream(d / "mod.toml") << text << "[[takes]]\nname = \"t\"\nutterances = [\"MOI AIMER(bogus) .\"]\n";
  o.signs_file = d / "mod.toml";
  r = signcom::synth::write_sample_corpus(d / "out", o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, signcom::ErrorCode::syntax);
  std::ofstream(d / "gloss.toml") << text << "[[takes]]\nname = \"t\"\nutterances = [\"MOI XYZZY .\"]\n";
  o.signs_file = d / "gloss.toml";
  r = signcom::synth::write_sample_corpus(d / "out", o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, signcom::ErrorCode::not_found);
  fs::remove_all(d);
}
