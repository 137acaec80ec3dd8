// The streamer over packs written by the real packer: sampling equals the reader's own decode at
// integer frames and interpolates between frames and across fragment boundaries; prefetch then
// idle never underruns; a fragment not prefetched underruns once, is reported once and arrives;
// LRU eviction and playhead pins under a tiny budget; a damaged fragment (payload or record) is
// reported once and never retried; shutdown with work pending; the frame thread allocates nothing.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <thread>
#include <vector>

#include "alloc_counter.h"
#include "pack_damage.h"
#include "signcom/stream/interpolate.h"
#include "signcom/stream/streamer.h"
#include "stream_test_util.h"
#include "tolerances.h"

namespace {

using signcom::BodyPart;
using signcom::kAllPartsMask;
using signcom::part_bit;
using signcom::pack::PackReader;
using signcom::stream::ReadMode;
using signcom::stream::Streamer;
using signcom::stream::StreamerConfig;
using signcom::stream::StreamEvent;
using signcom::stream::StreamEventKind;
using signcom::test::StreamFixture;
namespace tol = signcom::test;

constexpr std::uint32_t kFast = 0, kSlow = 1;

struct Built {
  StreamFixture fx;
  std::vector<std::byte> bytes;
  std::optional<PackReader> reader;
  explicit Built(bool damage_first_right_upper = false) {
    auto b = signcom::packer::build_pack_bytes(fx.input());
    if (!b) ADD_FAILURE() << b.error().to_string();
    bytes = std::move(*b);
    if (damage_first_right_upper) {
      auto probe = PackReader::from_bytes(bytes);
      const auto i = *probe->fragment_index(kFast, BodyPart::RightUpper, 0);
      const auto& f = probe->fragments()[i];
      bytes[f.offset + f.size / 2] ^= std::byte{0x5A};
    }
    auto r = PackReader::from_bytes(bytes);
    if (!r) ADD_FAILURE() << r.error().to_string();
    reader.emplace(std::move(*r));
  }
};

std::unique_ptr<Streamer> make(const PackReader& r, StreamerConfig c = {}) {
  auto s = Streamer::create(r, std::move(c));
  if (!s) ADD_FAILURE() << s.error().to_string();
  return s ? std::move(*s) : nullptr;
}

struct Pose {
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations;
  explicit Pose(std::size_t n) : rotations(n, glm::quat(1, 0, 0, 0)), translations(n, glm::vec3(0.0f)) {}
  signcom::anim::PoseView view() { return {rotations, translations}; }
};

float angle_between(const glm::quat& a, const glm::quat& b) {
  const float d = std::min(1.0f, std::abs(glm::dot(a, b)));
  return 2.0f * std::acos(d);
}

void expect_pose_eq(const Pose& got, const tol::DirectPose& want, std::uint32_t frame) {
  for (std::size_t j = 0; j < want.rotations.size(); ++j) {
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(got.rotations[j][c], want.rotations[j][c], tol::kStreamFloat)
          << "frame " << frame << " joint " << j;
    for (int c = 0; c < 3; ++c)
      if (want.translations[j] != glm::vec3(0.0f)) {
        EXPECT_NEAR(got.translations[j][c], want.translations[j][c], tol::kStreamFloat);
      }
  }
}

void check_integer_frames(Streamer& s, const PackReader& r) {
  for (std::uint32_t seq : {kFast, kSlow}) {
    for (std::uint32_t f = 0; f < r.sequences()[seq].frame_count; ++f) {
      Pose p(r.skeleton().joint_count());
      ASSERT_TRUE(s.sample(seq, f, kAllPartsMask, p.view())) << "seq " << seq << " frame " << f;
      expect_pose_eq(p, tol::direct_pose(r, seq, f), f);
    }
  }
}

TEST(Streamer, SamplingEqualsDirectDecodeAtIntegerFrames) {
  Built b;
  auto s = make(*b.reader);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->read_mode(), ReadMode::mmap);  // from_bytes has no file descriptor
  EXPECT_EQ(s->frame_count(kFast), StreamFixture::kFastFrames);
  EXPECT_DOUBLE_EQ(s->frame_rate(kFast), 100.0);
  EXPECT_EQ(s->frame_count(7), 0u);
  s->prefetch(kFast, 0, StreamFixture::kFastFrames - 1, kAllPartsMask);
  s->prefetch(kSlow, 0, StreamFixture::kSlowFrames - 1, kAllPartsMask);
  ASSERT_TRUE(s->wait_idle());
  check_integer_frames(*s, *b.reader);

  // Face markers at integer frames equal the direct decode, validity included.
  std::vector<glm::vec3> mk(StreamFixture::kMarkers);
  std::vector<std::uint8_t> valid(StreamFixture::kMarkers);
  for (std::uint32_t f = 0; f < StreamFixture::kFastFrames; ++f) {
    ASSERT_TRUE(s->sample_markers(kFast, f, mk, valid));
    const auto i = *b.reader->fragment_index(kFast, BodyPart::Face, f);
    const auto d = tol::decode_direct(*b.reader, i);
    const std::uint32_t local = f - b.reader->fragments()[i].first_frame;
    for (std::size_t m = 0; m < StreamFixture::kMarkers; ++m) {
      EXPECT_EQ(valid[m], d.valid[local * StreamFixture::kMarkers + m]);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(mk[m][c], d.markers[local * StreamFixture::kMarkers + m][c], tol::kStreamFloat);
    }
  }
  // Wrong marker count or a sequence without markers: false, nothing written.
  std::vector<glm::vec3> wrong(3);
  std::vector<std::uint8_t> wrong_valid(3);
  EXPECT_FALSE(s->sample_markers(kFast, 0, wrong, wrong_valid));
  EXPECT_FALSE(s->sample_markers(kSlow, 0, mk, valid));
  EXPECT_EQ(s->stats().underruns, 0u);
  EXPECT_EQ(s->stats().damaged, 0u);
}

TEST(Streamer, PreadFromAFileEqualsDirectDecode) {
  StreamFixture fx;
  const auto dir = tol::stream_scratch("pread");
  ASSERT_TRUE(signcom::packer::write_pack(fx.input(), dir / "p.scpk"));
  auto r = PackReader::open(dir / "p.scpk");
  ASSERT_TRUE(r) << r.error().to_string();
  for (ReadMode mode : {ReadMode::pread, ReadMode::mmap}) {
    StreamerConfig c;
    c.read_mode = mode;
    auto s = make(*r, c);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->read_mode(), mode);
    s->prefetch(kFast, 0, 100, kAllPartsMask);
    s->prefetch(kSlow, 0, 100, kAllPartsMask);
    ASSERT_TRUE(s->wait_idle());
    check_integer_frames(*s, *r);
    const auto st = s->stats();
    EXPECT_EQ(st.fragments_decoded, r->fragments().size());
    if (mode == ReadMode::pread) {
      // One read per block of the version-2 pack, covering every payload.
      EXPECT_EQ(st.reads, r->blocks().size());
      EXPECT_GE(st.bytes_read, r->sections()[5].size);
    }
    EXPECT_GT(st.bytes_read, 0u);
  }
  std::filesystem::remove_all(dir);
}

TEST(Streamer, InterpolatesBetweenFramesAndAcrossFragmentBoundaries) {
  Built b;
  const PackReader& r = *b.reader;
  auto s = make(r);
  ASSERT_TRUE(s);
  s->prefetch(kFast, 0, 100, kAllPartsMask);
  ASSERT_TRUE(s->wait_idle());
  // 3.5 inside the first fragment; 7.25 and 15.75 between the last frame of one fragment and the
  // first of the next (fragments of 8 frames).
  for (double x : {3.5, 7.25, 15.75}) {
    const auto f0 = static_cast<std::uint32_t>(x);
    const float t = static_cast<float>(x - f0);
    const auto a = tol::direct_pose(r, kFast, f0);
    const auto c = tol::direct_pose(r, kFast, f0 + 1);
    Pose p(r.skeleton().joint_count());
    ASSERT_TRUE(s->sample(kFast, x, kAllPartsMask, p.view()));
    for (std::size_t j = 0; j < p.rotations.size(); ++j) {
      // glm's slerp (shortest path) as the reference, and the arc split in the ratio t.
      glm::quat want = glm::slerp(a.rotations[j], c.rotations[j], t);
      if (glm::dot(want, p.rotations[j]) < 0.0f) want = -want;
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(p.rotations[j][k], want[k], tol::kStreamSlerp) << x << " joint " << j;
      EXPECT_NEAR(glm::length(p.rotations[j]), 1.0f, tol::kStreamFloat);
      const float whole = angle_between(a.rotations[j], c.rotations[j]);
      EXPECT_GT(whole, 0.15f);  // the fast motion turns about 0.2 rad per frame
      EXPECT_NEAR(angle_between(a.rotations[j], p.rotations[j]), t * whole, tol::kStreamSlerp);
    }
    const glm::vec3 root = a.translations[0] + (c.translations[0] - a.translations[0]) * t;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p.translations[0][k], root[k], tol::kStreamFloat * 100.0f);
  }
  // Clamped at both ends: before 0 is frame 0, past the end is the last frame.
  Pose lo(r.skeleton().joint_count()), hi(r.skeleton().joint_count());
  ASSERT_TRUE(s->sample(kFast, -3.0, kAllPartsMask, lo.view()));
  ASSERT_TRUE(s->sample(kFast, 1e9, kAllPartsMask, hi.view()));
  expect_pose_eq(lo, tol::direct_pose(r, kFast, 0), 0);
  expect_pose_eq(hi, tol::direct_pose(r, kFast, StreamFixture::kFastFrames - 1),
                 StreamFixture::kFastFrames - 1);
  ASSERT_TRUE(s->sample(kFast, std::nan(""), kAllPartsMask, lo.view()));
}

TEST(Streamer, InterpolationTakesTheShortArc) {
  const glm::quat a = glm::angleAxis(0.1f, glm::vec3(0, 1, 0));
  const glm::quat b = -glm::angleAxis(0.5f, glm::vec3(0, 1, 0));  // same rotation as +, other hemisphere
  const glm::quat m = signcom::stream::slerp_shortest(a, b, 0.5f);
  EXPECT_NEAR(angle_between(m, glm::angleAxis(0.3f, glm::vec3(0, 1, 0))), 0.0f, 1e-3f);
  EXPECT_NEAR(glm::length(m), 1.0f, tol::kStreamFloat);
  const auto p = signcom::stream::frame_pair(4.0, 5);
  EXPECT_EQ(p.f0, 4u);
  EXPECT_EQ(p.f1, 4u);
  EXPECT_EQ(p.t, 0.0f);
}

TEST(Streamer, PartsOutsideTheMaskAreLeftUntouched) {
  Built b;
  const PackReader& r = *b.reader;
  auto s = make(r);
  s->prefetch(kFast, 0, 100, kAllPartsMask);
  ASSERT_TRUE(s->wait_idle());
  Pose p(r.skeleton().joint_count());
  const glm::quat marker(0.5f, 0.5f, 0.5f, 0.5f);
  std::fill(p.rotations.begin(), p.rotations.end(), marker);
  ASSERT_TRUE(s->sample(kFast, 2.0, part_bit(BodyPart::RightFingers), p.view()));
  for (std::size_t j = 0; j < p.rotations.size(); ++j) {
    if (r.skeleton().parts[j] == BodyPart::RightFingers)
      EXPECT_NE(p.rotations[j], marker);
    else
      EXPECT_EQ(p.rotations[j], marker) << j;
  }
}

TEST(Streamer, PrefetchThenIdleNeverUnderruns) {
  Built b;
  const PackReader& r = *b.reader;
  auto s = make(r);
  Pose p(r.skeleton().joint_count());
  // Play "slow" at 60 Hz display rate: prefetch a 300 ms window ahead, let the streamer catch up,
  // then sample; the window always covers the playhead.
  for (int frame = 0; frame < 24; ++frame) {
    const double x = frame * 100.0 / 60.0;
    s->begin_frame();
    s->prefetch(kSlow, static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(x) + 30, kAllPartsMask);
    ASSERT_TRUE(s->wait_idle());
    ASSERT_TRUE(s->sample(kSlow, x, kAllPartsMask, p.view())) << x;
  }
  EXPECT_EQ(s->stats().underruns, 0u);
  EXPECT_EQ(s->stats().underrun_events, 0u);
}

TEST(Streamer, NotPrefetchedUnderrunsIsReportedOnceAndArrives) {
  Built b;
  const PackReader& r = *b.reader;
  std::vector<StreamEvent> events;
  events.reserve(16);
  StreamerConfig c;
  c.on_event = [&events](const StreamEvent& e) { events.push_back(e); };
  auto s = make(r, c);
  Pose p(r.skeleton().joint_count());
  const auto before = p.rotations;
  EXPECT_FALSE(s->sample(kFast, 9.5, part_bit(BodyPart::RightUpper), p.view()));
  EXPECT_FALSE(s->sample(kFast, 9.5, part_bit(BodyPart::RightUpper), p.view()));
  EXPECT_EQ(p.rotations, before);  // the caller's last pose is kept
  ASSERT_TRUE(s->wait_idle());
  // The same frame, once the refill the underrun asked for has been decoded.
  EXPECT_TRUE(s->sample(kFast, 9.5, part_bit(BodyPart::RightUpper), p.view()));
  const auto st = s->stats();
  EXPECT_GE(st.underruns, 1u);
  EXPECT_LE(st.underruns, 2u);  // the second call may already find it
  EXPECT_EQ(st.underrun_events, 1u);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, StreamEventKind::underrun);
  EXPECT_EQ(events[0].part, BodyPart::RightUpper);
  EXPECT_EQ(events[0].fragment, *r.fragment_index(kFast, BodyPart::RightUpper, 9));
  EXPECT_EQ(events[0].frame, 9u);
  // Only the fragment the underrun needed was read.
  EXPECT_EQ(st.fragments_decoded, 1u);
}

TEST(Streamer, LeastRecentlyUsedIsEvictedUnderATinyBudget) {
  Built b;
  const PackReader& r = *b.reader;
  auto probe = make(r);
  const std::size_t slot = probe->stats().slot_bytes;
  probe.reset();
  StreamerConfig c;
  c.pool_budget_bytes = 2 * slot + slot / 2;  // two slots
  auto s = make(r, c);
  EXPECT_EQ(s->stats().pool_slots, 2u);
  EXPECT_LE(s->stats().pool_bytes, c.pool_budget_bytes);
  const auto lb = part_bit(BodyPart::LowerBody);
  Pose p(r.skeleton().joint_count());
  s->prefetch(kSlow, 0, 7, lb);   // A
  s->prefetch(kSlow, 8, 15, lb);  // B
  ASSERT_TRUE(s->wait_idle());
  ASSERT_TRUE(s->sample(kSlow, 1.0, lb, p.view()));  // A used after B: B is least recently used
  s->prefetch(kSlow, 16, 23, lb);                    // C evicts B
  ASSERT_TRUE(s->wait_idle());
  EXPECT_EQ(s->stats().evictions, 1u);
  EXPECT_TRUE(s->sample(kSlow, 1.0, lb, p.view()));
  EXPECT_TRUE(s->sample(kSlow, 17.0, lb, p.view()));
  EXPECT_EQ(s->stats().underruns, 0u);
  EXPECT_FALSE(s->sample(kSlow, 9.0, lb, p.view()));  // B is gone: an underrun, which refills it
  EXPECT_EQ(s->stats().underruns, 1u);
  ASSERT_TRUE(s->wait_idle());
  EXPECT_TRUE(s->sample(kSlow, 9.0, lb, p.view()));
  EXPECT_EQ(s->stats().pool_used_slots, 2u);
  EXPECT_EQ(s->stats().evictions, 2u);  // A (least recently used then) made room for B
}

TEST(Streamer, FragmentsOfTheCurrentPlayheadAreNeverEvicted) {
  Built b;
  const PackReader& r = *b.reader;
  auto probe = make(r);
  const std::size_t slot = probe->stats().slot_bytes;
  probe.reset();
  StreamerConfig c;
  c.pool_budget_bytes = 2 * slot;
  auto s = make(r, c);
  const auto lb = part_bit(BodyPart::LowerBody);
  Pose p(r.skeleton().joint_count());
  s->prefetch(kSlow, 0, 15, lb);  // fragments 0 and 1 fill the pool
  ASSERT_TRUE(s->wait_idle());
  s->begin_frame();
  ASSERT_TRUE(s->sample(kSlow, 7.5, lb, p.view()));  // the playhead straddles both
  s->prefetch(kSlow, 16, 23, lb);                    // no slot may be taken
  ASSERT_TRUE(s->wait_idle());
  EXPECT_EQ(s->stats().evictions, 0u);
  EXPECT_EQ(s->stats().pool_full, 1u);
  s->begin_frame();
  EXPECT_TRUE(s->sample(kSlow, 7.5, lb, p.view()));  // still there, one frame later
  // Two frames without sampling them release the pins; the request then goes through.
  s->begin_frame();
  s->begin_frame();
  s->begin_frame();
  s->prefetch(kSlow, 16, 23, lb);
  ASSERT_TRUE(s->wait_idle());
  EXPECT_EQ(s->stats().evictions, 1u);
  EXPECT_TRUE(s->sample(kSlow, 17.0, lb, p.view()));
}

TEST(Streamer, BudgetBelowTwoFragmentsIsRefused) {
  Built b;
  StreamerConfig c;
  c.pool_budget_bytes = 100;
  auto s = Streamer::create(*b.reader, c);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, signcom::ErrorCode::bad_value);
  c = {};
  c.request_capacity = 0;
  EXPECT_FALSE(Streamer::create(*b.reader, c));
}

TEST(Streamer, DamagedFragmentIsReportedOnceAndNeverRetried) {
  Built b(/*damage_first_right_upper=*/true);
  const PackReader& r = *b.reader;
  std::atomic<int> damaged_events{0};
  std::atomic<int> code{-1};
  StreamerConfig c;
  c.on_event = [&](const StreamEvent& e) {
    if (e.kind != StreamEventKind::damaged) return;
    damaged_events.fetch_add(1);
    code.store(e.error != nullptr ? static_cast<int>(e.error->code) : -2);
  };
  auto s = make(r, c);
  for (int i = 0; i < 3; ++i) s->prefetch(kFast, 0, 100, kAllPartsMask);
  ASSERT_TRUE(s->wait_idle());
  const auto bad = *r.fragment_index(kFast, BodyPart::RightUpper, 0);
  EXPECT_TRUE(s->is_damaged(bad));
  EXPECT_EQ(s->stats().damaged, 1u);
  EXPECT_EQ(damaged_events.load(), 1);
  EXPECT_EQ(code.load(), static_cast<int>(signcom::ErrorCode::checksum));
  Pose p(r.skeleton().joint_count());
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(s->sample(kFast, 3.0, kAllPartsMask, p.view()));
  ASSERT_TRUE(s->wait_idle());
  const auto st = s->stats();
  EXPECT_EQ(st.damaged, 1u);
  EXPECT_EQ(st.damaged_samples, 5u);
  EXPECT_EQ(st.underruns, 0u);
  EXPECT_EQ(st.fragments_decoded, r.sequences()[kFast].block_count * 5 - 1);  // 4 joint parts + face
  // The other parts of that frame, and the next fragment of the same part, still sample.
  EXPECT_TRUE(s->sample(kFast, 3.0, kAllPartsMask & ~part_bit(BodyPart::RightUpper), p.view()));
  EXPECT_TRUE(s->sample(kFast, 9.0, kAllPartsMask, p.view()));
  EXPECT_FALSE(s->sample(kFast, 7.5, kAllPartsMask, p.view()));  // straddles the damaged one
}

TEST(Streamer, DamagedRecordIsReportedLikeADamagedPayload) {
  // The record of the fast take's first RightUpper fragment points past the end of the pack, outside
  // its block's extent (the sequences checksum recomputed): the reader opens it, the streamer reports it once
  // with the reader's error and never reads it; that part holds while the others sample.
  StreamFixture fx;
  auto built = signcom::packer::build_pack_bytes(fx.input());
  ASSERT_TRUE(built) << built.error().to_string();
  std::vector<std::byte> bytes = std::move(*built);
  auto probe = PackReader::from_bytes(bytes);
  ASSERT_TRUE(probe);
  const auto bad = *probe->fragment_index(kFast, BodyPart::RightUpper, 0);
  signcom::pack::format::store<std::uint64_t>(bytes, signcom::test::record_at(bytes, bad),
                                              signcom::pack::format::align_up(bytes.size(), 16) + 4096);
  signcom::test::fix_checksums(bytes);
  auto r = PackReader::from_bytes(bytes);
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_EQ(r->damaged_fragments().size(), 1u);
  std::atomic<int> damaged_events{0};
  std::string message;  // written on the streaming thread before wait_idle() returns
  StreamerConfig c;
  c.on_event = [&](const StreamEvent& e) {
    if (e.kind != StreamEventKind::damaged) return;
    damaged_events.fetch_add(1);
    if (e.fragment == bad && e.error != nullptr) message = e.error->to_string();
  };
  auto s = make(*r, c);
  for (int i = 0; i < 3; ++i) s->prefetch(kFast, 0, 100, kAllPartsMask);
  ASSERT_TRUE(s->wait_idle());
  EXPECT_TRUE(s->is_damaged(bad));
  EXPECT_EQ(damaged_events.load(), 1);
  EXPECT_EQ(message, r->damaged_fragments()[0].error.to_string());
  EXPECT_NE(message.find("lies outside its block's extent"), std::string::npos) << message;
  Pose p(r->skeleton().joint_count());
  EXPECT_FALSE(s->sample(kFast, 3.0, kAllPartsMask, p.view()));
  EXPECT_TRUE(s->sample(kFast, 3.0, kAllPartsMask & ~part_bit(BodyPart::RightUpper), p.view()));
  EXPECT_TRUE(s->sample(kFast, 9.0, kAllPartsMask, p.view()));
  const auto st = s->stats();
  EXPECT_EQ(st.damaged, 1u);
  EXPECT_EQ(st.underruns, 0u);
  EXPECT_EQ(st.fragments_decoded, r->sequences()[kFast].block_count * 5 - 1);
}

TEST(Streamer, ShutdownWithRequestsPendingIsClean) {
  Built b;
  for (int round = 0; round < 20; ++round) {
    auto s = make(*b.reader);
    for (int i = 0; i < 200; ++i) s->prefetch(i % 2 == 0 ? kFast : kSlow, 0, 100, kAllPartsMask);
    // Destroyed at once: the thread stops after the fragment it is decoding.
  }
  auto idle = make(*b.reader);  // never asked for anything
  SUCCEED();
}

TEST(Streamer, RingFullDropsRequestsAndCountsThem) {
  Built b;
  StreamerConfig c;
  c.request_capacity = 2;
  auto s = make(*b.reader, c);
  for (int i = 0; i < 1000; ++i) s->prefetch(kSlow, 0, 39, kAllPartsMask);
  ASSERT_TRUE(s->wait_idle());
  const auto st = s->stats();
  EXPECT_EQ(st.requests + st.requests_dropped + st.prefetch_hits, 1000u);
  Pose p(b.reader->skeleton().joint_count());
  EXPECT_TRUE(s->sample(kSlow, 20.0, kAllPartsMask, p.view()));
}

TEST(Streamer, PrefetchOfDecodedFramesQueuesNothing) {
  Built b;
  const PackReader& r = *b.reader;
  auto probe = make(r);
  const std::size_t slot = probe->stats().slot_bytes;
  probe.reset();
  StreamerConfig c;
  c.pool_budget_bytes = 2 * slot;  // two slots
  auto s = make(r, c);
  const auto lb = part_bit(BodyPart::LowerBody);
  s->prefetch(kSlow, 0, 7, lb);  // A
  ASSERT_TRUE(s->wait_idle());
  EXPECT_EQ(s->stats().requests, 1u);
  for (int i = 0; i < 10; ++i) s->prefetch(kSlow, 0, 7, lb);  // A is decoded: nothing is queued
  EXPECT_EQ(s->stats().requests, 1u);
  EXPECT_EQ(s->stats().prefetch_hits, 10u);
  s->prefetch(kSlow, 8, 15, lb);  // B is not: queued
  ASSERT_TRUE(s->wait_idle());
  EXPECT_EQ(s->stats().requests, 2u);
  // A prefetch that queues nothing still marks its fragments as used: A, asked for after B, is kept
  // when C needs a slot and B is evicted.
  s->prefetch(kSlow, 0, 7, lb);
  EXPECT_EQ(s->stats().requests, 2u);
  s->prefetch(kSlow, 16, 23, lb);  // C
  ASSERT_TRUE(s->wait_idle());
  EXPECT_EQ(s->stats().evictions, 1u);
  Pose p(r.skeleton().joint_count());
  EXPECT_TRUE(s->sample(kSlow, 3.0, lb, p.view()));
  EXPECT_TRUE(s->sample(kSlow, 17.0, lb, p.view()));
  EXPECT_EQ(s->stats().underruns, 0u);
  // A range partly decoded is queued whole; the streaming thread loads only what is missing.
  const std::uint64_t decoded = s->stats().fragments_decoded;
  s->prefetch(kSlow, 0, 15, lb);
  ASSERT_TRUE(s->wait_idle());
  EXPECT_EQ(s->stats().requests, 4u);
  EXPECT_EQ(s->stats().fragments_decoded, decoded + 1);
}

TEST(Streamer, BadArgumentsReturnFalseWithoutWork) {
  Built b;
  auto s = make(*b.reader);
  Pose p(b.reader->skeleton().joint_count());
  EXPECT_FALSE(s->sample(99, 0.0, kAllPartsMask, p.view()));
  s->prefetch(99, 0, 10, kAllPartsMask);
  s->prefetch(kSlow, 0, 10, 0);
  s->prefetch(kSlow, 1000, 5000, kAllPartsMask);  // clamped to the last fragment
  ASSERT_TRUE(s->wait_idle());
  EXPECT_EQ(s->stats().requests, 1u);
  EXPECT_TRUE(s->sample(kSlow, 39.0, kAllPartsMask, p.view()));
}

TEST(Streamer, FrameThreadCallsDoNotAllocate) {
  Built b;
  const PackReader& r = *b.reader;
  auto probe = make(r);
  const std::size_t slot = probe->stats().slot_bytes;
  probe.reset();
  StreamerConfig c;
  c.pool_budget_bytes = 6 * slot;  // small, so that the streamer evicts while we sample
  int underrun_events = 0;
  c.on_event = [&underrun_events](const StreamEvent&) { ++underrun_events; };
  auto s = make(r, c);
  Pose p(r.skeleton().joint_count());
  std::vector<glm::vec3> mk(StreamFixture::kMarkers);
  std::vector<std::uint8_t> valid(StreamFixture::kMarkers);
  {
    // The counter sees this thread's allocations.
    const std::size_t probe_before = signcom::test::thread_allocations();
    auto v = std::make_unique<int>(1);
    ASSERT_EQ(signcom::test::thread_allocations(), probe_before + 1);
  }
  const std::size_t before = signcom::test::thread_allocations();
  for (int frame = 0; frame < 2000; ++frame) {
    const std::uint32_t seq = (frame / 50) % 2 == 0 ? kFast : kSlow;
    const double x = std::fmod(frame * 0.37, static_cast<double>(s->frame_count(seq)));
    s->begin_frame();
    s->prefetch(seq, static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(x) + 8, kAllPartsMask);
    (void)s->sample(seq, x, kAllPartsMask, p.view());
    (void)s->sample_markers(kFast, x, mk, valid);
    (void)s->stats();
  }
  EXPECT_EQ(signcom::test::thread_allocations() - before, 0u);
  ASSERT_TRUE(s->wait_idle());
  EXPECT_GT(s->stats().fragments_decoded, 0u);
}

TEST(Streamer, ConcurrentEvictionNeverHandsOutAnotherFragmentsData) {
  // The frame thread samples while the streamer evicts and refills a pool of 3 slots as fast as it
  // can; every successful sample must equal the direct decode.
  Built b;
  const PackReader& r = *b.reader;
  auto probe = make(r);
  const std::size_t slot = probe->stats().slot_bytes;
  probe.reset();
  StreamerConfig c;
  c.pool_budget_bytes = 3 * slot;
  auto s = make(r, c);
  std::vector<tol::DirectPose> want;
  for (std::uint32_t f = 0; f < StreamFixture::kSlowFrames; ++f)
    want.push_back(tol::direct_pose(r, kSlow, f));
  std::mt19937 rng(7);
  Pose p(r.skeleton().joint_count());
  int ok = 0;
  const auto lb = part_bit(BodyPart::LowerBody);
  // At least 20000 samples, and then on until 200 have succeeded (an optimised build can finish the
  // 20000 before the streaming thread is first scheduled), within a generous deadline.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (int i = 0; i < 20000 || (ok < 200 && std::chrono::steady_clock::now() < deadline); ++i) {
    const auto f = static_cast<std::uint32_t>(rng() % StreamFixture::kSlowFrames);
    if (i % 3 == 0) s->prefetch(kSlow, f, f, lb);
    if (i >= 20000) std::this_thread::yield();
    if (s->sample(kSlow, f, lb, p.view())) {
      ++ok;
      for (int k = 0; k < 4; ++k)
        ASSERT_NEAR(p.rotations[0][k], want[f].rotations[0][k], tol::kStreamFloat) << i;
      for (int k = 0; k < 3; ++k)
        ASSERT_NEAR(p.translations[0][k], want[f].translations[0][k], tol::kStreamFloat * 100.0f);
    }
  }
  EXPECT_GT(ok, 0);
  EXPECT_GT(s->stats().evictions, 0u);
}

}  // namespace
