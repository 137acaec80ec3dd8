// The Director driven frame by frame: no socket, no GL, no real time (a fake clock). The planner is
// the real one over the sample pack; the frames are the timeline times a 60 Hz loop would show.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../plan/plan_test_util.h"
#include "signcom/director/director.h"

namespace signcom::director {
namespace {

constexpr double kFps = 60.0;

std::int64_t g_now_ns = 1'000'000'000;
std::int64_t fake_clock() {
  return g_now_ns;
}

ipc::Incoming say(std::vector<std::string> glosses, ipc::Priority priority = ipc::Priority::queue,
                  std::int64_t request_id = 1) {
  ipc::SayRequest r;
  for (auto& g : glosses) {
    ipc::SayItem item;
    item.gloss = std::move(g);
    r.glosses.push_back(std::move(item));
  }
  r.priority = priority;
  r.received_ns = g_now_ns;
  ipc::Incoming in;
  in.client = 7;
  in.request_id = request_id;
  in.command.emplace(ipc::SayCommand{std::move(r)});
  return in;
}

ipc::Incoming command(ipc::Command c, std::int64_t request_id = 1) {
  ipc::Incoming in;
  in.client = 7;
  in.request_id = request_id;
  in.command.emplace(std::move(c));
  return in;
}

// The kinds of the outputs, as text ("reply", "accepted", "sign-start 0", "done cancelled", ...).
std::vector<std::string> kinds(const std::vector<Output>& out) {
  std::vector<std::string> k;
  for (const Output& o : out) {
    if (const auto* r = std::get_if<Reply>(&o)) {
      k.push_back(r->error ? "error-reply" : "reply");
    } else if (std::holds_alternative<Accepted>(o)) {
      k.push_back("accepted");
    } else if (std::holds_alternative<Prefetch>(o)) {
      k.push_back("prefetch");
    } else if (std::holds_alternative<SettingChanged>(o)) {
      k.push_back("setting");
    } else if (const auto* e = std::get_if<Event>(&o)) {
      switch (e->kind) {
        case ipc::EventKind::sign_start:
          k.push_back("sign-start " + std::to_string(e->sign_index));
          break;
        case ipc::EventKind::sign_end:
          k.push_back("sign-end " + std::to_string(e->sign_index));
          break;
        case ipc::EventKind::utterance_done:
          k.push_back(std::string("done ") + std::string(ipc::to_string(e->reason)) + " " +
                      std::to_string(e->utterance));
          break;
        default:
          k.push_back("event");
          break;
      }
    }
  }
  return k;
}

class DirectorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::sample_pack_path().empty()) GTEST_SKIP() << "assets/corpus or signcom-dbtool missing";
    auto pack = pack::PackReader::open(test::sample_pack_path().string());
    ASSERT_TRUE(pack) << pack.error().to_string();
    pack_ = std::make_unique<pack::PackReader>(std::move(*pack));
    auto planner = plan::Planner::create(*pack_);
    ASSERT_TRUE(planner) << planner.error().to_string();
    planner_ = std::make_unique<plan::Planner>(std::move(*planner));
    for (const auto& g : planner_->index().list_glosses()) glosses_.emplace_back(g.gloss);
    ASSERT_GE(glosses_.size(), 3u);
    DirectorConfig c;
    c.fps = kFps;
    c.clock = &fake_clock;
    director_.emplace(*planner_, c);
    pose_.assign(pack_->skeleton().joint_count(), glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  }

  // One frame: begin_frame (a handover restarts the timeline clock one period in), then
  // frame_shown with pose_. Appends every output to `all`; returns true on a handover.
  bool frame(std::vector<Output>& all) {
    std::vector<Output> out;
    auto tl = director_->begin_frame(out);
    if (tl) {
      handed_ = std::move(tl);
      t_ = 1.0 / kFps;
    } else {
      t_ += 1.0 / kFps;
    }
    g_now_ns += 16'666'667;
    ShownFrame f;
    f.time = t_;
    f.shown_ns = g_now_ns;
    f.rotations = pose_;
    director_->frame_shown(f, out);
    for (Output& o : out) all.push_back(std::move(o));
    return handed_.has_value() && tl.has_value();
  }

  std::unique_ptr<pack::PackReader> pack_;
  std::unique_ptr<plan::Planner> planner_;
  std::optional<Director> director_;
  std::vector<std::string> glosses_;
  std::vector<glm::quat> pose_;
  std::optional<anim::Timeline> handed_;
  double t_ = 0.0;
};

TEST_F(DirectorTest, SayRepliesThenPlaysItsSignsInOrder) {
  std::vector<Output> out;
  ASSERT_TRUE(director_->handle(say({glosses_[0], glosses_[1]}), out));
  auto k = kinds(out);
  // Prefetch ranges first (the streamer is asked before the reply is encoded), then the reply and
  // the accepted event.
  ASSERT_GE(k.size(), 3u);
  EXPECT_EQ(k[0], "prefetch");
  EXPECT_EQ(k[k.size() - 2], "reply");
  EXPECT_EQ(k.back(), "accepted");
  const auto& accepted = std::get<Accepted>(out.back());
  EXPECT_EQ(accepted.plan.utterance, 1u);
  EXPECT_EQ(accepted.plan.planned_ns, g_now_ns);  // the fake clock
  ASSERT_EQ(accepted.plan.signs.size(), 2u);
  EXPECT_TRUE(director_->busy());

  std::vector<Output> frames;
  int handovers = 0;
  for (int i = 0; i < 60 * 20 && director_->busy(); ++i) handovers += frame(frames) ? 1 : 0;
  EXPECT_EQ(handovers, 1);
  // A queued utterance is prefetched again just before it takes over.
  std::erase_if(frames, [](const Output& o) { return std::holds_alternative<Prefetch>(o); });
  EXPECT_FALSE(director_->busy());
  EXPECT_EQ(kinds(frames), (std::vector<std::string>{"sign-start 0", "sign-end 0", "sign-start 1",
                                                     "sign-end 1", "done finished 1"}));
  // shown_ns never goes back, and the sign events carry the request's times.
  std::int64_t last = 0;
  for (const Output& o : frames) {
    const auto& e = std::get<Event>(o);
    EXPECT_GE(e.shown_ns, last);
    last = e.shown_ns;
    if (e.kind == ipc::EventKind::sign_start) {
      EXPECT_EQ(e.planned_ns, accepted.plan.planned_ns);
    }
  }
}

TEST_F(DirectorTest, InterruptCancelsWhatPlaysAndHandsOverTheShownPose) {
  std::vector<Output> out;
  ASSERT_TRUE(director_->handle(say({glosses_[0]}), out));
  std::vector<Output> frames;
  for (int i = 0; i < 20; ++i) frame(frames);
  // The pose shown last: every joint turned by a distinct angle.
  for (std::size_t j = 0; j < pose_.size(); ++j)
    pose_[j] = glm::angleAxis(0.01f * static_cast<float>(j + 1), glm::vec3(0.0f, 0.0f, 1.0f));
  frame(frames);
  out.clear();
  ASSERT_TRUE(director_->handle(say({glosses_[1]}, ipc::Priority::interrupt, 2), out));
  auto k = kinds(out);
  // The reply and the accepted event of the new utterance, then the old one's end.
  ASSERT_GE(k.size(), 3u);
  EXPECT_EQ(k[k.size() - 3], "reply");
  EXPECT_EQ(k[k.size() - 2], "accepted");
  EXPECT_EQ(k.back(), "done cancelled 1");

  out.clear();
  auto tl = director_->begin_frame(out);
  ASSERT_TRUE(tl.has_value());
  // The hold controller keeps the shown pose at t = 0 and fades out over kHandoverFade.
  const anim::ControllerSpec* hold = nullptr;
  for (std::size_t i = 0; i < tl->controller_count(); ++i) {
    const auto c = tl->controller(static_cast<anim::ControllerId>(i));
    if (c.spec && c.spec->label == "handover/hold") hold = c.spec;
  }
  ASSERT_NE(hold, nullptr);
  EXPECT_EQ(hold->priority, kHoldPriority);
  EXPECT_DOUBLE_EQ(hold->fade_out, kHandoverFade);
  EXPECT_EQ(hold->parts & part_bit(BodyPart::Face), 0u);
  const auto& keys = std::get<anim::KeyframeParams>(hold->params).keys;
  ASSERT_EQ(keys.size(), 1u);
  ASSERT_EQ(keys[0].joints.size(), pose_.size());
  for (std::size_t j = 0; j < pose_.size(); ++j) {
    EXPECT_EQ(keys[0].joints[j].joint, j);
    EXPECT_FLOAT_EQ(keys[0].joints[j].rotation.w, pose_[j].w);
    EXPECT_FLOAT_EQ(keys[0].joints[j].rotation.z, pose_[j].z);
  }
  // No second handover for the same interrupt.
  EXPECT_FALSE(director_->begin_frame(out).has_value());
}

TEST_F(DirectorTest, QueuedUtteranceTakesOverWhenTheLastSignEnded) {
  std::vector<Output> out;
  ASSERT_TRUE(director_->handle(say({glosses_[0]}), out));
  ASSERT_TRUE(director_->handle(say({glosses_[2]}, ipc::Priority::queue, 2), out));
  // The queued one is expected to start after the first one.
  std::vector<const Accepted*> accepted;
  for (const Output& o : out)
    if (const auto* a = std::get_if<Accepted>(&o)) accepted.push_back(a);
  ASSERT_EQ(accepted.size(), 2u);
  EXPECT_GT(accepted[1]->plan.expected_start_ns, accepted[0]->plan.expected_start_ns);
  std::vector<Output> frames;
  int handovers = 0;
  for (int i = 0; i < 60 * 30 && director_->busy(); ++i) handovers += frame(frames) ? 1 : 0;
  EXPECT_EQ(handovers, 2);
  const auto k = kinds(frames);
  // The first utterance's last sign ends, it is done, then the second one's sign starts.
  std::vector<std::string> signs;
  for (const auto& s : k)
    if (s.rfind("prefetch", 0) != 0) signs.push_back(s);
  EXPECT_EQ(signs, (std::vector<std::string>{"sign-start 0", "sign-end 0", "done finished 1", "sign-start 0",
                                             "sign-end 0", "done finished 2"}));
}

TEST_F(DirectorTest, CancelBlendsToIdleAndUnknownIdsAreNamed) {
  std::vector<Output> out;
  ASSERT_TRUE(director_->handle(say({glosses_[0]}), out));
  std::vector<Output> frames;
  for (int i = 0; i < 5; ++i) frame(frames);
  out.clear();
  ASSERT_TRUE(director_->handle(command(ipc::CancelCommand{std::nullopt}), out));
  EXPECT_EQ(kinds(out), (std::vector<std::string>{"reply", "done cancelled 1"}));
  EXPECT_EQ(std::get<Reply>(out[0]).data, "{\"cancelled\":[1]}");
  // An idle timeline takes over, with the hold.
  out.clear();
  auto tl = director_->begin_frame(out);
  ASSERT_TRUE(tl.has_value());
  EXPECT_FALSE(director_->busy());
  out.clear();
  ASSERT_TRUE(director_->handle(command(ipc::CancelCommand{ipc::UtteranceId{9}}), out));
  ASSERT_EQ(out.size(), 1u);
  const auto& r = std::get<Reply>(out[0]);
  ASSERT_TRUE(r.error.has_value());
  EXPECT_EQ(r.error->code, ErrorCode::not_found);
  EXPECT_EQ(r.error->where, "utterance");
}

TEST_F(DirectorTest, ReplaceOfAPendingUtteranceKeepsItsPlaceInTheQueue) {
  std::vector<Output> out;
  ASSERT_TRUE(director_->handle(say({glosses_[0]}), out));
  ASSERT_TRUE(director_->handle(say({glosses_[1]}, ipc::Priority::queue, 2), out));
  out.clear();
  ASSERT_TRUE(director_->handle(
      command(ipc::ReplaceCommand{2, std::get<ipc::SayCommand>(*say({glosses_[2]}).command).say}), out));
  auto k = kinds(out);
  EXPECT_EQ(k.back(), "done replaced 2");
  std::vector<Output> frames;
  for (int i = 0; i < 60 * 30 && director_->busy(); ++i) frame(frames);
  k = kinds(frames);
  EXPECT_NE(std::find(k.begin(), k.end(), "done finished 3"), k.end());
  EXPECT_EQ(std::find(k.begin(), k.end(), "done finished 2"), k.end());
}

TEST_F(DirectorTest, PropertiesAreCheckedStoredAndAnnounced) {
  std::vector<Output> out;
  ASSERT_TRUE(
      director_->handle(command(ipc::SetCommand{ipc::Property::gaze, std::string(ipc::kGazeViewer)}), out));
  EXPECT_EQ(kinds(out), (std::vector<std::string>{"reply", "setting"}));
  EXPECT_EQ(director_->settings().gaze, Gaze::viewer);
  EXPECT_EQ(std::get<Reply>(out[0]).data, ipc::property_json(ipc::Property::gaze, std::string("viewer")));
  out.clear();
  ASSERT_TRUE(director_->handle(command(ipc::SetCommand{ipc::Property::gaze, false}), out));
  EXPECT_EQ(director_->settings().gaze, Gaze::off);
  out.clear();
  ASSERT_TRUE(director_->handle(command(ipc::GetCommand{ipc::Property::gaze}), out));
  EXPECT_EQ(std::get<Reply>(out[0]).data, ipc::property_json(ipc::Property::gaze, false));
  out.clear();
  ASSERT_TRUE(
      director_->handle(command(ipc::SetCommand{ipc::Property::camera, std::string("ceiling")}), out));
  ASSERT_EQ(out.size(), 1u);  // refused: no SettingChanged
  EXPECT_EQ(std::get<Reply>(out[0]).error->code, ErrorCode::not_found);
  EXPECT_EQ(director_->settings().camera, "upper_body");
  out.clear();
  ASSERT_TRUE(director_->handle(command(ipc::SetCommand{ipc::Property::idle, false}), out));
  EXPECT_FALSE(director_->settings().idle);
  // `stats` is not the Director's.
  EXPECT_FALSE(director_->handle(command(ipc::StatsCommand{}), out));
}

TEST_F(DirectorTest, SignStartingPredictsTheNextSignStartEvent) {
  std::vector<Output> out;
  ASSERT_TRUE(director_->handle(say({glosses_[0]}), out));
  std::vector<Output> frames;
  for (int i = 0; i < 60 * 10 && director_->busy(); ++i) {
    const auto next = director_->sign_starting(t_ + 1.0 / kFps);
    std::vector<Output> one;
    frame(one);
    const auto k = kinds(one);
    const bool started = std::find(k.begin(), k.end(), "sign-start 0") != k.end();
    // The prediction uses the timeline time of the coming frame: it matches, except at the handover
    // frame whose time restarts.
    if (i > 0) {
      EXPECT_EQ(next.has_value(), started) << "frame " << i;
    }
  }
}

TEST(DirectorMapping, FieldsOneToOne) {
  ipc::SayRequest r;
  ipc::SayItem a;
  a.gloss = "MOI";
  a.reverse = true;
  a.speed = 2.0;
  a.repeat = 3;
  a.location = ipc::Location{"", std::array<double, 3>{0.25, 1.5, -0.1}};
  ipc::SayItem b;
  b.gloss = "AMI";
  b.location = ipc::Location{"left", std::nullopt};
  r.glosses = {a, b};
  auto u = to_utterance(r, 0.5);
  ASSERT_TRUE(u.has_value()) << u.error().to_string();
  ASSERT_EQ(u->signs.size(), 2u);
  ASSERT_EQ(u->clauses.size(), 1u);
  EXPECT_EQ(u->clauses[0].first, 0u);
  EXPECT_EQ(u->clauses[0].count, 2u);
  const plan::SignRequest& s = u->signs[0];
  EXPECT_EQ(s.gloss, "MOI");
  EXPECT_TRUE(s.reverse);
  EXPECT_DOUBLE_EQ(s.speed, 1.0);  // 2 x the 0.5 speed property
  EXPECT_EQ(s.repeat, 3u);
  ASSERT_TRUE(s.location.has_value());
  // Metres, x to the avatar's right -> cm, x toward the signer's left.
  EXPECT_FLOAT_EQ(s.location->x, -25.0f);
  EXPECT_FLOAT_EQ(s.location->y, 150.0f);
  EXPECT_FLOAT_EQ(s.location->z, -10.0f);
  EXPECT_EQ(s.where, "glosses[0]");
  ASSERT_TRUE(u->signs[1].location.has_value());
  EXPECT_EQ(*u->signs[1].location, *plan::locus_position("left"));
  EXPECT_FALSE(u->signs[1].reverse);
  EXPECT_DOUBLE_EQ(u->signs[1].speed, 0.5);
}

TEST(DirectorMapping, UnknownLocusNamesIt) {
  ipc::SayRequest r;
  ipc::SayItem a;
  a.gloss = "MOI";
  r.glosses = {a, a};
  r.glosses[1].location = ipc::Location{"behind", std::nullopt};
  auto u = to_utterance(r, 1.0);
  ASSERT_FALSE(u.has_value());
  EXPECT_EQ(u.error().code, ErrorCode::not_found);
  EXPECT_EQ(u.error().where, "glosses[1].location");
  EXPECT_NE(u.error().message.find("'behind'"), std::string::npos);
}

}  // namespace
}  // namespace signcom::director
