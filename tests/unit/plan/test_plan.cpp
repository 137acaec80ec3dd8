// The planner: the dynamic programme against brute force, the story syntax, errors, spelling,
// reverse play, reproduction of a take from its own occurrences, and the smoothness of every join
// of the two stories against the recorded takes.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "plan_test_util.h"
#include "signcom/import/bvh.h"
#include "signcom/plan/min_cost_path.h"
#include "signcom/plan/planner.h"
#include "signcom/stream/streamer.h"
#include "tolerances.h"

namespace signcom::plan {
namespace {

TEST(MinCostPath, MatchesBruteForce) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t layers = 1 + rng() % 5;
    std::vector<std::uint32_t> sizes(layers);
    for (auto& s : sizes) s = 1 + rng() % 4;
    std::vector<std::vector<double>> unary(layers);
    std::vector<std::vector<std::vector<double>>> join(layers);
    std::uniform_real_distribution<double> u(0.0, 10.0);
    for (std::size_t i = 0; i < layers; ++i) {
      for (std::uint32_t b = 0; b < sizes[i]; ++b) unary[i].push_back(u(rng));
      if (i > 0) join[i].assign(sizes[i - 1], std::vector<double>(sizes[i]));
      if (i > 0)
        for (auto& row : join[i])
          for (auto& c : row) c = u(rng);
    }
    const PathResult r = min_cost_path(
        sizes, [&](std::size_t i, std::uint32_t c) { return unary[i][c]; },
        [&](std::size_t i, std::uint32_t a, std::uint32_t b) { return join[i][a][b]; });
    // Brute force over every combination.
    double best = std::numeric_limits<double>::infinity();
    std::vector<std::uint32_t> idx(layers, 0);
    while (true) {
      double c = 0.0;
      for (std::size_t i = 0; i < layers; ++i)
        c += unary[i][idx[i]] + (i > 0 ? join[i][idx[i - 1]][idx[i]] : 0.0);
      best = std::min(best, c);
      std::size_t k = 0;
      while (k < layers && ++idx[k] == sizes[k]) idx[k++] = 0;
      if (k == layers) break;
    }
    ASSERT_NEAR(r.cost, best, 1e-9) << "trial " << trial;
    double check = 0.0;
    for (std::size_t i = 0; i < layers; ++i)
      check += unary[i][r.choice[i]] + (i > 0 ? join[i][r.choice[i - 1]][r.choice[i]] : 0.0);
    EXPECT_NEAR(check, r.cost, 1e-9);
  }
}

TEST(ParseUtterance, StorySyntax) {
  auto u = parse_utterance("MOI DEMANDER AMI : TOI VOULOIR QUOI ?\nBEN AIMER(reverse,fast) #PARIS .", "t");
  ASSERT_TRUE(u.has_value()) << u.error().to_string();
  ASSERT_EQ(u->signs.size(), 9u);
  EXPECT_EQ(u->signs[6].gloss, "BEN");
  EXPECT_TRUE(u->signs[7].reverse);
  EXPECT_NEAR(u->signs[7].speed, kFastSpeed, 1e-12);
  EXPECT_TRUE(u->signs[8].spell);
  EXPECT_EQ(u->signs[8].gloss, "PARIS");
  EXPECT_NEAR(u->signs[2].pause_after, kRolePause, 1e-12);
  ASSERT_EQ(u->clauses.size(), 2u);
  EXPECT_EQ(u->clauses[0].kind, ClauseKind::question);
  EXPECT_EQ(u->clauses[0].count, 6u);
  EXPECT_EQ(u->clauses[1].kind, ClauseKind::statement);
  EXPECT_EQ(u->signs[8].where, "t:2:25");
  auto m = parse_utterance("INVITER(at=left,repeat=2,speed=1.5)");
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->signs[0].repeat, 2u);
  ASSERT_TRUE(m->signs[0].location.has_value());
  EXPECT_EQ(*m->signs[0].location, *locus_position("left"));
  auto comment = parse_utterance("# a comment\nMOI");
  ASSERT_TRUE(comment.has_value());
  EXPECT_EQ(comment->signs.size(), 1u);
}

TEST(ParseUtterance, Errors) {
  auto a = parse_utterance("MOI amis", "t");
  ASSERT_FALSE(a.has_value());
  EXPECT_EQ(a.error().code, ErrorCode::syntax);
  EXPECT_EQ(a.error().where, "t:1:5");
  auto b = parse_utterance("MOI(loud)", "t");
  ASSERT_FALSE(b.has_value());
  EXPECT_EQ(b.error().code, ErrorCode::bad_value);
  EXPECT_NE(b.error().message.find("loud"), std::string::npos);
  auto c = parse_utterance("MOI(repeat=0)");
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().code, ErrorCode::bad_value);
  EXPECT_FALSE(parse_utterance("   \n# only a comment\n").has_value());
  EXPECT_FALSE(parse_utterance("MOI(fast").has_value());
}

class PlannerSample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto path = test::sample_pack_path();
    if (path.empty()) return;
    auto p = pack::PackReader::open(path);
    ASSERT_TRUE(p.has_value()) << p.error().to_string();
    pack_ = new pack::PackReader(std::move(*p));
    auto pl = Planner::create(*pack_);
    ASSERT_TRUE(pl.has_value()) << pl.error().to_string();
    planner_ = new Planner(std::move(*pl));
    EXPECT_TRUE(planner_->warnings().empty());
  }
  static void TearDownTestSuite() {
    delete planner_;
    delete pack_;
    planner_ = nullptr;
    pack_ = nullptr;
  }
  void SetUp() override {
    if (!planner_) GTEST_SKIP() << "assets/corpus or signcom-dbtool missing";
  }
  static Plan must_plan(std::string_view text, const PlanOptions& o = {}) {
    auto u = parse_utterance(text);
    EXPECT_TRUE(u.has_value()) << u.error().to_string();
    auto p = planner_->plan(*u, o);
    EXPECT_TRUE(p.has_value()) << p.error().to_string();
    return p ? *p : Plan{};
  }
  // Samples `tl` at `t` through a fresh evaluation after the streamer has what it needs.
  static void sample(anim::Timeline& tl, stream::Streamer& s, double t, std::vector<glm::quat>& rot,
                     std::vector<glm::vec3>& trans) {
    tl.evaluate(t, anim::PoseView{rot, trans});
    s.wait_idle();
    tl.evaluate(t, anim::PoseView{rot, trans});
  }
  static std::string read(const std::string& rel) {
    std::ifstream f(std::string(SIGNCOM_SOURCE_DIR) + "/" + rel);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  static inline pack::PackReader* pack_ = nullptr;
  static inline Planner* planner_ = nullptr;
};

TEST_F(PlannerSample, UnknownGlossIsRefusedByName) {
  auto u = parse_utterance("MOI PARIS", "say");
  ASSERT_TRUE(u.has_value());
  auto p = planner_->plan(*u);
  ASSERT_FALSE(p.has_value());
  EXPECT_EQ(p.error().code, ErrorCode::not_found);
  EXPECT_NE(p.error().message.find("'PARIS'"), std::string::npos) << p.error().message;
  EXPECT_EQ(p.error().where, "say:1:5");
}

TEST_F(PlannerSample, FingerspellsWhatTheCorpusLacks) {
  PlanOptions o;
  o.fingerspell = true;
  const Plan p = must_plan("MOI PARIS #AMI", o);
  ASSERT_EQ(p.signs.size(), 1u + 5u + 3u);
  EXPECT_FALSE(p.signs[0].fingerspelled);
  const std::string letters = "PARISAMI";
  for (std::size_t i = 0; i < letters.size(); ++i) {
    EXPECT_TRUE(p.signs[1 + i].fingerspelled);
    EXPECT_EQ(p.signs[1 + i].gloss, std::string(1, letters[i]));
  }
  ASSERT_EQ(p.fingerspelled.size(), 2u);
  EXPECT_EQ(p.fingerspelled[0], "PARIS");
  EXPECT_EQ(p.fingerspelled[1], "AMI");
  for (std::size_t i = 1; i < p.signs.size(); ++i) {
    EXPECT_GT(p.signs[i].start, p.signs[i - 1].end);
    EXPECT_GE(p.signs[i].transition_in, kTransitionMin);
  }
}

TEST_F(PlannerSample, DynamicProgrammeBeatsOrEqualsGreedy) {
  const std::string story = read("assets/stories/cocktail.txt");
  const Plan best = must_plan(story);
  PlanOptions g;
  g.greedy_first = true;
  const Plan first = must_plan(story, g);
  std::printf("cocktail: total join cost %.1f (first occurrences: %.1f), %zu signs, %.2f s\n",
              best.total_cost, first.total_cost, best.signs.size(), best.duration);
  EXPECT_LE(best.total_cost, first.total_cost + 1e-9);
}

TEST_F(PlannerSample, ReversePlaysBackwardsFrameForFrame) {
  PlanOptions o;
  o.only_sequence = 0;  // take01 records AIMER forwards
  const Plan fwd = must_plan("AIMER", o);
  const Plan rev = must_plan("AIMER(reverse)", o);
  ASSERT_EQ(fwd.signs.size(), 1u);
  ASSERT_EQ(rev.signs.size(), 1u);
  EXPECT_FALSE(fwd.signs[0].reverse);
  EXPECT_TRUE(rev.signs[0].reverse);
  auto s = stream::Streamer::create(*pack_);
  ASSERT_TRUE(s.has_value());
  auto tf = planner_->build_timeline(fwd);
  auto tr = planner_->build_timeline(rev);
  ASSERT_TRUE(tf && tr);
  tf->set_source(s->get());
  tr->set_source(s->get());
  const std::size_t n = pack_->skeleton().joint_count();
  std::vector<glm::quat> a(n), b(n);
  std::vector<glm::vec3> ta(n), tb(n);
  const double len = fwd.signs[0].end - fwd.signs[0].start;
  ASSERT_NEAR(len, rev.signs[0].end - rev.signs[0].start, 1e-9);
  const auto joints = pack_->part_joints(BodyPart::RightUpper);
  int checked = 0;
  for (double tau = 0.0; tau <= len + 1e-9; tau += 0.01) {
    sample(*tf, **s, fwd.signs[0].start + tau, a, ta);
    sample(*tr, **s, rev.signs[0].start + (len - tau), b, tb);
    for (std::uint16_t j : joints) {
      const float d = std::fabs(glm::dot(a[j], b[j]));
      ASSERT_GT(d, 1.0f - 1e-6f) << "tau " << tau << " joint " << j;
    }
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

// Plans the glosses of one take, allowed only that take's occurrences, and compares the output at
// each sign's centre with the take's BVH: within the pack's rotation quantisation.
TEST_F(PlannerSample, ReproducesATakeFromItsOwnOccurrences) {
  const char* takes[] = {"take01", "take02", "take03"};
  auto s = stream::Streamer::create(*pack_);
  ASSERT_TRUE(s.has_value());
  const std::size_t n = pack_->skeleton().joint_count();
  for (std::uint32_t seq = 0; seq < 3; ++seq) {
    auto bvh =
        import::read_bvh_file(std::string(SIGNCOM_SOURCE_DIR) + "/assets/corpus/" + takes[seq] + ".bvh");
    ASSERT_TRUE(bvh.has_value()) << bvh.error().to_string();
    // The pack's own quantisation error on this take: its decoded rotations against the BVH.
    const std::vector<glm::quat> decoded = test::decode_rotations(*pack_, seq);
    // Rotation angle of a^-1 b in double (acos of a float dot product cannot resolve small angles).
    auto angle_between = [](glm::quat a, glm::quat b) {
      const glm::dquat d = glm::inverse(glm::normalize(glm::dquat(a))) * glm::normalize(glm::dquat(b));
      return static_cast<float>(2.0 * std::atan2(glm::length(glm::dvec3(d.x, d.y, d.z)), std::fabs(d.w)));
    };
    float tol = 0.0f;
    for (std::uint32_t f = 0; f < bvh->motion.frame_count; ++f)
      for (std::size_t j = 0; j < n; ++j)
        tol = std::max(tol, angle_between(bvh->motion.frame_rotations(f)[j], decoded[f * n + j]));
    tol += test::kStreamSlerp;
    // The take's right-hand occurrences in time order: its first 14 signs.
    std::vector<const Occurrence*> occ;
    for (const Occurrence& o : planner_->occurrences().all())
      if (o.sequence == seq && (o.tier_parts & kRightHandMask) != 0) occ.push_back(&o);
    std::sort(occ.begin(), occ.end(), [](auto* x, auto* y) { return x->frame_in < y->frame_in; });
    occ.resize(std::min<std::size_t>(occ.size(), 14));
    Utterance u;
    for (const Occurrence* o : occ) {
      SignRequest r;
      r.gloss = std::string(planner_->index().gloss_name(o->gloss));
      r.reverse = o->recorded_reversed;
      u.signs.push_back(r);
    }
    u.clauses.push_back({0, static_cast<std::uint32_t>(u.signs.size()), ClauseKind::statement});
    PlanOptions po;
    po.only_sequence = seq;
    auto plan = planner_->plan(u, po);
    ASSERT_TRUE(plan.has_value()) << plan.error().to_string();
    auto tl = planner_->build_timeline(*plan);
    ASSERT_TRUE(tl.has_value());
    tl->set_source(s->get());
    tl->set_gaze(false);  // the eyes are generated (gaze_job.h), not the take's: compare recorded motion
    std::vector<glm::quat> rot(n);
    std::vector<glm::vec3> trans(n);
    float worst = 0.0f;
    for (const PlannedSign& p : plan->signs) {
      const Occurrence& o = *p.occurrence;
      EXPECT_FALSE(p.reverse);
      const double rate = pack_->sequences()[seq].rate;
      const std::uint32_t first = o.frame_in + o.trim_in, last = o.frame_out - 1 - o.trim_out;
      const std::uint32_t centre = (first + last) / 2;
      sample(*tl, **s, p.start + (centre - first) / (rate * p.speed), rot, trans);
      const auto ref = bvh->motion.frame_rotations(centre);
      if (std::getenv("PLAN_DEBUG"))
        for (std::size_t j = 0; j < n; ++j)
          if (pack_->skeleton().parts[j] != BodyPart::LowerBody &&
              angle_between(decoded[centre * n + j], rot[j]) > 1e-5f)
            std::printf("  %s frame %u joint %s err %g\n", p.gloss.c_str(), centre,
                        pack_->skeleton().names[j].c_str(),
                        static_cast<double>(angle_between(decoded[centre * n + j], rot[j])));
      for (std::size_t j = 0; j < n; ++j) {
        if (pack_->skeleton().parts[j] == BodyPart::LowerBody) continue;  // the idle layer's
        const float angle = angle_between(ref[j], rot[j]);
        worst = std::max(worst, angle);
        // And against the decoded pack itself: the same frame, up to float slerp.
        EXPECT_LE(angle_between(decoded[centre * n + j], rot[j]), test::kStreamSlerp)
            << takes[seq] << " " << p.gloss;
        EXPECT_LE(angle, tol) << takes[seq] << " " << p.gloss << " frame " << centre << " joint "
                              << pack_->skeleton().names[j];
      }
    }
    std::printf(
        "%s: %zu signs reproduced, max joint error %.4f deg (pack quantisation error on the take %.4f deg)\n",
        takes[seq], plan->signs.size(), static_cast<double>(glm::degrees(worst)),
        static_cast<double>(glm::degrees(tol)));
  }
}

// Every join of the two stories: peak angular acceleration and jerk over the joints in the window
// of the join (its pause and transition, 50 ms either side), against the 99th percentile of the
// per-frame peaks within the recorded takes.
TEST_F(PlannerSample, StoryJoinsStayWithinTheTakes) {
  const std::size_t n = pack_->skeleton().joint_count();
  std::vector<double> take_acc, take_jerk;
  for (std::uint32_t seq = 0; seq < 3; ++seq) {
    const auto peaks =
        test::angular_peaks(test::decode_rotations(*pack_, seq), n, pack_->sequences()[seq].rate);
    take_acc.insert(take_acc.end(), peaks.accel.begin() + 2, peaks.accel.end() - 1);
    take_jerk.insert(take_jerk.end(), peaks.jerk.begin() + 2, peaks.jerk.end() - 1);
  }
  const double p99_acc = test::percentile(take_acc, 0.99), p99_jerk = test::percentile(take_jerk, 0.99);
  std::printf("takes: p99 of per-frame peak angular acceleration %.0f rad/s^2, jerk %.0f rad/s^3\n", p99_acc,
              p99_jerk);
  auto s = stream::Streamer::create(*pack_);
  ASSERT_TRUE(s.has_value());
  for (const char* story : {"assets/stories/cocktail.txt", "assets/stories/dialogue.txt"}) {
    const Plan plan = must_plan(read(story));
    auto tl = planner_->build_timeline(plan);
    ASSERT_TRUE(tl.has_value());
    tl->set_source(s->get());
    const double rate = 100.0;
    const auto frames = static_cast<std::size_t>(plan.duration * rate) + 1;
    std::vector<glm::quat> all(frames * n), rot(n);
    std::vector<glm::vec3> trans(n);
    for (std::size_t f = 0; f < frames; ++f) {
      sample(*tl, **s, static_cast<double>(f) / rate, rot, trans);
      std::copy(rot.begin(), rot.end(), all.begin() + static_cast<std::ptrdiff_t>(f * n));
    }
    const auto peaks = test::angular_peaks(all, n, rate);
    double worst_acc = 0.0, worst_jerk = 0.0;
    for (std::size_t i = 1; i < plan.signs.size(); ++i) {
      const PlannedSign& p = plan.signs[i];
      const double a = p.start - p.transition_in - p.pause_before - 0.05, b = p.start + 0.05;
      double acc = 0.0, jerk = 0.0;
      for (auto f = static_cast<std::size_t>(std::max(0.0, a * rate));
           f <= static_cast<std::size_t>(b * rate) && f < frames; ++f) {
        acc = std::max(acc, peaks.accel[f]);
        jerk = std::max(jerk, peaks.jerk[f]);
      }
      worst_acc = std::max(worst_acc, acc);
      worst_jerk = std::max(worst_jerk, jerk);
      EXPECT_LE(acc, p99_acc) << story << " join " << plan.signs[i - 1].gloss << " -> " << p.gloss;
      EXPECT_LE(jerk, p99_jerk) << story << " join " << plan.signs[i - 1].gloss << " -> " << p.gloss;
    }
    std::printf(
        "%s: %zu joins, worst peak acceleration %.0f rad/s^2 (%.0f%% of p99), jerk %.0f rad/s^3 (%.0f%% of "
        "p99)\n",
        story, plan.signs.size() - 1, worst_acc, 100.0 * worst_acc / p99_acc, worst_jerk,
        100.0 * worst_jerk / p99_jerk);
  }
}

}  // namespace
}  // namespace signcom::plan
