// The pack writer, read back through the player's own reader: a synthetic motion with several
// parts, a face marker set and a partial last fragment round-trips within quantisation tolerance;
// write_pack replaces its output atomically; bad input is refused before anything is written.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "pack_test_data.h"
#include "pack_tolerances.h"
#include "signcom/pack/pack_reader.h"
#include "signcom/packer/pack_writer.h"
#include "tolerances.h"

namespace {

namespace fs = std::filesystem;
using signcom::BodyPart;
using signcom::ErrorCode;
using signcom::part_bit;
using signcom::pack::FragmentBuffers;
using signcom::pack::FragmentView;
using signcom::pack::PackReader;
using signcom::packer::PackInput;

constexpr std::uint32_t kFramesA = 21;  // blocks of 8: 8 + 8 + 5
constexpr std::uint32_t kFramesB = 9;   // 8 + 1
constexpr std::size_t kMarkers = 4;

struct Fixture {
  signcom::Skeleton skeleton = signcom::test::small_skeleton();
  signcom::Motion a = signcom::test::synthetic_motion(skeleton, kFramesA);
  signcom::Motion b = signcom::test::synthetic_motion(skeleton, kFramesB, 1.0 / 120.0);
  signcom::MarkerSet face = signcom::test::synthetic_markers(kMarkers, kFramesA);
  PackInput input() const {
    PackInput in;
    in.skeleton = skeleton;
    in.sequences = {{"seqA", &a, &face}, {"seqB", &b, nullptr}};
    in.index_section = {std::byte{1}, std::byte{2}, std::byte{3}};
    in.face_section = {std::byte{9}};
    in.fragment_frames = 8;
    return in;
  }
};

std::vector<std::byte> read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<std::byte> b(c.size());
  std::transform(c.begin(), c.end(), b.begin(), [](char x) { return static_cast<std::byte>(x); });
  return b;
}

// A fresh, empty folder per test.
fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("signcom_pack_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> dir_entries(const fs::path& d) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(d)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Rotation angle from a to b, computed in double from the relative rotation (a dot product near 1
// in float cannot resolve angles under about 7e-4 rad).
float angle_between(const glm::quat& a, const glm::quat& b) {
  const glm::dquat r = glm::conjugate(glm::normalize(glm::dquat(a))) * glm::normalize(glm::dquat(b));
  return static_cast<float>(2.0 * std::atan2(glm::length(glm::dvec3(r.x, r.y, r.z)), std::abs(r.w)));
}

TEST(PackWriter, RoundTripWithinQuantisationTolerance) {
  Fixture fx;
  signcom::packer::PackStats st;
  auto bytes = signcom::packer::build_pack_bytes(fx.input(), &st);
  ASSERT_TRUE(bytes) << bytes.error().to_string();
  auto pack = PackReader::from_bytes(*bytes);
  ASSERT_TRUE(pack) << pack.error().to_string();
  const PackReader& r = *pack;

  EXPECT_EQ(r.format_version(), 2u);
  EXPECT_EQ(r.page_size(), 4096u);
  EXPECT_EQ(r.unit(), "cm");
  EXPECT_TRUE(r.skeleton().same_hierarchy(fx.skeleton, 0.0f));
  EXPECT_EQ(r.skeleton().parts, fx.skeleton.parts);
  ASSERT_EQ(r.skeleton().end_sites.size(), 1u);
  EXPECT_EQ(r.skeleton().end_sites[0].offset, fx.skeleton.end_sites[0].offset);
  EXPECT_EQ(std::vector<std::uint8_t>(r.animated_translation().begin(), r.animated_translation().end()),
            fx.a.animated_translation);
  EXPECT_EQ(r.index_section().size(), 3u);
  EXPECT_EQ(r.face_section().size(), 1u);
  EXPECT_EQ(r.fragment_frames(), 8u);
  ASSERT_EQ(r.sequences().size(), 2u);
  const auto& qa = r.sequences()[0];
  EXPECT_EQ(qa.name, "seqA");
  EXPECT_EQ(qa.frame_count, kFramesA);
  EXPECT_DOUBLE_EQ(qa.rate, 100.0);
  EXPECT_TRUE(std::ranges::equal(qa.marker_labels, fx.face.labels));
  EXPECT_EQ(qa.block_count, 3u);
  const signcom::PartMask joints = part_bit(BodyPart::LowerBody) | part_bit(BodyPart::RightUpper) |
                                   part_bit(BodyPart::RightFingers) | part_bit(BodyPart::LeftUpper);
  EXPECT_EQ(qa.parts, joints | part_bit(BodyPart::Face));
  const auto& qb = r.sequences()[1];
  EXPECT_EQ(qb.parts, joints);
  EXPECT_NEAR(qb.rate, 120.0, 1e-9);
  EXPECT_TRUE(qb.marker_labels.empty());
  EXPECT_EQ(r.find_sequence("seqB"), 1u);
  EXPECT_FALSE(r.find_sequence("nope"));

  // Stats follow the definition of raw bytes.
  EXPECT_EQ(st.raw_motion_bytes, std::uint64_t{kFramesA + kFramesB} * (12 + 16 * 5));
  EXPECT_EQ(st.raw_face_bytes, std::uint64_t{kFramesA} * 12 * kMarkers);
  EXPECT_EQ(st.fragments, 3u * 5 + 2u * 4);
  EXPECT_EQ(r.fragments().size(), st.fragments);
  EXPECT_EQ(st.file_bytes, bytes->size());
  EXPECT_EQ(st.metadata_bytes + st.packed_bytes + st.padding_bytes, st.file_bytes);

  // Every fragment decodes to the source within the codec's bit tolerances.
  const auto precision = signcom::packer::rotation_precision_from_skeleton(fx.skeleton);
  const int bits = signcom::packer::CodecOptions{}.rotation_bits;
  for (std::uint32_t s = 0; s < 2; ++s) {
    const signcom::Motion& m = s == 0 ? fx.a : fx.b;
    for (int p = 0; p < signcom::kBodyPartCount; ++p) {
      const auto part = static_cast<BodyPart>(p);
      const auto table = r.fragments(s, part);
      for (std::uint32_t k = 0; k < table.size(); ++k) {
        const auto& f = table[k];
        EXPECT_EQ(f.offset % 16, 0u);
        EXPECT_EQ(f.first_frame, k * 8);
        EXPECT_EQ(f.frame_count, std::min(8u, m.frame_count - k * 8));
        FragmentBuffers buffers;
        const FragmentView v = buffers.fit(r.fragment_shape(r.sequences()[s].part_first[p] + k));
        auto ok = r.decode_fragment(s, part, k, v);
        ASSERT_TRUE(ok) << ok.error().to_string();
        const auto joints_of = r.part_joints(part);
        for (std::uint32_t i = 0; i < v.frame_count; ++i) {
          const std::uint32_t frame = f.first_frame + i;
          for (std::size_t j = 0; j < joints_of.size(); ++j)
            EXPECT_LE(
                angle_between(v.rotations[i * joints_of.size() + j], m.frame_rotations(frame)[joints_of[j]]),
                signcom::test::pack_rotation_angle(bits, precision[joints_of[j]]))
                << "seq " << s << " part " << p << " frame " << frame << " joint " << joints_of[j];
          if (v.translated_count == 1) {
            // The root moves by about 20 cm over these frames; 200 cm bounds the magnitude.
            const float tol = signcom::test::codec_position(20.0f, 16, 200.0f);
            for (int c = 0; c < 3; ++c)
              EXPECT_NEAR(v.translations[i][c], signcom::test::synthetic_root(frame)[c], tol);
          }
          for (std::size_t mi = 0; mi < v.marker_count; ++mi) {
            const bool want = signcom::test::synthetic_marker_valid(mi, frame);
            EXPECT_EQ(v.marker_valid[i * kMarkers + mi], want ? 1 : 0);
            if (!want) continue;
            // Markers lie on an absolute grid of marker_step (each axis rounded by half a step).
            const float tol = signcom::packer::CodecOptions{}.marker_step * 0.5f + 1e-5f;
            for (int c = 0; c < 3; ++c)
              EXPECT_NEAR(v.markers[i * kMarkers + mi][c], signcom::test::synthetic_marker(mi, frame)[c],
                          tol);
          }
        }
      }
    }
  }
  EXPECT_TRUE(r.verify().empty());
}

TEST(PackWriter, FragmentLookupIsComputedFromTheFrame) {
  Fixture fx;
  auto bytes = signcom::packer::build_pack_bytes(fx.input());
  ASSERT_TRUE(bytes);
  auto r = PackReader::from_bytes(*bytes);
  ASSERT_TRUE(r);
  for (std::uint32_t frame = 0; frame < kFramesA; ++frame) {
    for (BodyPart part : {BodyPart::LowerBody, BodyPart::RightFingers, BodyPart::Face}) {
      const auto i = r->fragment_index(0, part, frame);
      ASSERT_TRUE(i);
      const auto& f = r->fragments()[*i];
      EXPECT_EQ(f.part, part);
      EXPECT_EQ(f.sequence, 0u);
      EXPECT_LE(f.first_frame, frame);
      EXPECT_LT(frame, f.first_frame + f.frame_count);
    }
  }
  EXPECT_FALSE(r->fragment_index(0, BodyPart::LowerBody, kFramesA));
  EXPECT_FALSE(r->fragment_index(0, BodyPart::Spine, 0));  // no joints in Spine
  EXPECT_FALSE(r->fragment_index(1, BodyPart::Face, 0));   // seqB has no markers
  EXPECT_FALSE(r->fragment_index(2, BodyPart::LowerBody, 0));
  auto missing = r->fragment_payload(1, BodyPart::LowerBody, 2);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::not_found);
}

TEST(PackWriter, WritePackMatchesBuildPackBytes) {
  Fixture fx;
  const fs::path dir = scratch_dir("write");
  const fs::path out = dir / "corpus.scpk";
  std::size_t calls = 0, total = 0;
  auto st = signcom::packer::write_pack(fx.input(), out, [&](const signcom::packer::PackProgress& p) {
    ++calls;
    total = p.fragments_total;
    return true;
  });
  ASSERT_TRUE(st) << st.error().to_string();
  EXPECT_EQ(calls, st->fragments);
  EXPECT_EQ(total, st->fragments);
  auto bytes = signcom::packer::build_pack_bytes(fx.input());
  ASSERT_TRUE(bytes);
  EXPECT_EQ(read_file(out), *bytes);
  EXPECT_EQ(dir_entries(dir), std::vector<std::string>{"corpus.scpk"});
  auto r = PackReader::open(out);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_GE(r->native_handle(), 0);
  EXPECT_TRUE(r->verify().empty());
  // A moved reader keeps its mapping.
  PackReader moved = std::move(*r);
  EXPECT_TRUE(moved.verify().empty());
  fs::remove_all(dir);
}

TEST(PackWriter, CancelledWriteLeavesTheExistingPackAndNoTemporary) {
  Fixture fx;
  const fs::path dir = scratch_dir("cancel");
  const fs::path out = dir / "corpus.scpk";
  PackInput first = fx.input();
  first.sequences.pop_back();
  ASSERT_TRUE(signcom::packer::write_pack(first, out));
  const auto before = read_file(out);
  auto st = signcom::packer::write_pack(fx.input(), out, [](const signcom::packer::PackProgress& p) {
    return p.fragments_done < 3;  // fails after the temporary file holds three fragments
  });
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, ErrorCode::io);
  EXPECT_EQ(read_file(out), before);
  EXPECT_EQ(dir_entries(dir), std::vector<std::string>{"corpus.scpk"});
  fs::remove_all(dir);
}

TEST(PackWriter, FailedRenameRemovesTheTemporary) {
  Fixture fx;
  const fs::path dir = scratch_dir("rename");
  const fs::path out = dir / "corpus.scpk";
  fs::create_directories(out / "keep");  // a non-empty folder where the pack should go: rename fails
  auto st = signcom::packer::write_pack(fx.input(), out);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, ErrorCode::io);
  EXPECT_TRUE(fs::is_directory(out / "keep"));
  EXPECT_EQ(dir_entries(dir), std::vector<std::string>{"corpus.scpk"});
  fs::remove_all(dir);
}

TEST(PackWriter, MissingFolderIsAnIoError) {
  Fixture fx;
  const fs::path dir = scratch_dir("missing");
  auto st = signcom::packer::write_pack(fx.input(), dir / "no" / "such" / "corpus.scpk");
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, ErrorCode::io);
  EXPECT_TRUE(dir_entries(dir).empty());
  fs::remove_all(dir);
}

TEST(PackWriter, BadInputIsRefusedBeforeWriting) {
  Fixture fx;
  const fs::path dir = scratch_dir("bad");
  const fs::path out = dir / "corpus.scpk";
  auto expect_refused = [&](const PackInput& in, ErrorCode code) {
    auto st = signcom::packer::write_pack(in, out);
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().code, code) << st.error().to_string();
    EXPECT_TRUE(dir_entries(dir).empty());
  };
  PackInput in = fx.input();
  in.fragment_frames = 0;
  expect_refused(in, ErrorCode::bad_value);
  in.fragment_frames = signcom::pack::format::kMaxFragmentFrames + 1;
  expect_refused(in, ErrorCode::bad_value);
  in = fx.input();
  in.sequences[1].name = "seqA";
  expect_refused(in, ErrorCode::bad_value);
  in = fx.input();
  in.sequences[1].motion = nullptr;
  expect_refused(in, ErrorCode::bad_value);
  signcom::Motion other = fx.b;
  other.skeleton.names[2] = "Elsewhere";
  in = fx.input();
  in.sequences[1].motion = &other;
  expect_refused(in, ErrorCode::mismatch);
  signcom::MarkerSet short_face = signcom::test::synthetic_markers(kMarkers, kFramesA - 1);
  in = fx.input();
  in.sequences[0].face = &short_face;
  expect_refused(in, ErrorCode::mismatch);
  signcom::Motion fixed_root = fx.b;
  fixed_root.animated_translation[0] = 0;
  in = fx.input();
  in.sequences[1].motion = &fixed_root;
  expect_refused(in, ErrorCode::mismatch);
  in = fx.input();
  in.skeleton.parts[1] = BodyPart::Face;
  expect_refused(in, ErrorCode::bad_value);
  fs::remove_all(dir);
}

TEST(PackWriter, PackWithoutSequencesIsValid) {
  Fixture fx;
  PackInput in = fx.input();
  in.sequences.clear();
  auto bytes = signcom::packer::build_pack_bytes(in);
  ASSERT_TRUE(bytes) << bytes.error().to_string();
  // Header and metadata only: version 2 pads the fragments section to 16 bytes, not to a page.
  EXPECT_EQ(bytes->size() % 16, 0u);
  EXPECT_LT(bytes->size(), 4096u);
  auto r = PackReader::from_bytes(*bytes);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_TRUE(r->sequences().empty());
  EXPECT_TRUE(r->fragments().empty());
  EXPECT_TRUE(r->verify().empty());
}

// Version 2's layout (docs/pack-format.md, "Fragments section"): block by block, the parts of a
// block back to back in ascending part order from the extent's start, 16-byte aligned; each extent
// where place_extent puts it; and the padding is only what that needs. Version 1, still written on request,
// gives every payload its own page.
TEST(PackWriter, Version2PacksEachBlockIntoOneExtent) {
  Fixture fx;
  PackInput in = fx.input();
  signcom::packer::PackStats st;
  auto bytes = signcom::packer::build_pack_bytes(in, &st);
  ASSERT_TRUE(bytes) << bytes.error().to_string();
  auto r = PackReader::from_bytes(*bytes);
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_EQ(r->blocks().size(), 3u + 2u);
  std::uint64_t end = r->sections()[5].offset;
  std::uint64_t padding = 0;
  for (const auto b : r->blocks()) {
    const auto& q = r->sequences()[b.sequence];
    const auto again = r->block_extent(b.sequence, b.block);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->offset, b.offset);
    EXPECT_EQ(again->size, b.size);
    EXPECT_FALSE(b.damaged);
    EXPECT_EQ(b.offset, signcom::pack::format::place_extent(end, b.size, 4096));
    EXPECT_LE(signcom::pack::format::pages_touched(b.offset, b.size, 4096), (b.size + 4095) / 4096 + 1);
    padding += b.offset - end;
    std::uint64_t at = b.offset;
    for (int p = 0; p < signcom::kBodyPartCount; ++p) {
      if (q.part_first[static_cast<std::size_t>(p)] == signcom::pack::format::kNoFragment) continue;
      const auto& f = r->fragments()[q.part_first[static_cast<std::size_t>(p)] + b.block];
      EXPECT_EQ(f.offset, (at + 15) / 16 * 16)
          << "sequence " << b.sequence << " block " << b.block << " part " << p;
      padding += f.offset - at;
      at = f.offset + f.size;
    }
    EXPECT_EQ(at, b.offset + b.size);
    end = at;
  }
  EXPECT_EQ(end, bytes->size());
  EXPECT_EQ(padding, st.padding_bytes);
  EXPECT_EQ(st.metadata_bytes + st.packed_bytes + st.padding_bytes, st.file_bytes);
  EXPECT_TRUE(r->verify().empty());
  EXPECT_FALSE(r->block_extent(0, 3));
  EXPECT_EQ(r->max_fragment_shape().block_bytes,
            std::ranges::max(r->blocks(), {}, &signcom::pack::BlockInfo::size).size);

  // The same content as version 1: the same payloads, each on its own page, more padding.
  in.format_version = 1;
  signcom::packer::PackStats st1;
  auto v1 = signcom::packer::build_pack_bytes(in, &st1);
  ASSERT_TRUE(v1) << v1.error().to_string();
  auto r1 = PackReader::from_bytes(*v1);
  ASSERT_TRUE(r1) << r1.error().to_string();
  EXPECT_EQ(r1->format_version(), 1u);
  EXPECT_TRUE(r1->blocks().empty());
  EXPECT_FALSE(r1->block_extent(0, 0));
  EXPECT_EQ(st1.packed_bytes, st.packed_bytes);
  EXPECT_GT(st1.padding_bytes, st.padding_bytes);
  ASSERT_EQ(r1->fragments().size(), r->fragments().size());
  for (std::uint32_t i = 0; i < r->fragments().size(); ++i) {
    const auto a = r->fragment_payload(i), b = r1->fragment_payload(i);
    ASSERT_TRUE(a && b) << i;
    EXPECT_TRUE(std::ranges::equal(*a, *b)) << i;
    EXPECT_EQ(r1->fragments()[i].offset % 4096, 0u);
  }
  EXPECT_TRUE(r1->verify().empty());

  in.format_version = 3;
  auto v3 = signcom::packer::build_pack_bytes(in);
  ASSERT_FALSE(v3);
  EXPECT_EQ(v3.error().code, signcom::ErrorCode::unsupported);
}

// place_extent: packed after the previous block, unless that costs a page a short pad avoids.
TEST(PackWriter, PlaceExtentPadsOnlyWhereItSavesAPageCheaply) {
  using signcom::pack::format::kMaxExtentPadding;
  using signcom::pack::format::pages_touched;
  using signcom::pack::format::place_extent;
  EXPECT_EQ(kMaxExtentPadding, 1024u);
  EXPECT_EQ(place_extent(100, 200, 4096), 112u);     // fits in the rest of the page
  EXPECT_EQ(place_extent(4000, 200, 4096), 4096u);   // would straddle, 96 bytes of zeros avoid it
  EXPECT_EQ(place_extent(4000, 96, 4096), 4000u);    // ends exactly at the page boundary
  EXPECT_EQ(place_extent(3200, 7200, 4096), 4096u);  // 2 pages needed, 3 touched from 3200: pad 896
  EXPECT_EQ(place_extent(1000, 7200, 4096), 1008u);  // 3 pages touched, but 3096 zeros would be needed
  EXPECT_EQ(place_extent(1000, 5000, 4096), 1008u);  // 2 pages either way
  for (std::uint64_t end = 0; end < 3 * 4096; end += 37)
    for (std::uint64_t size = 1; size < 3 * 4096; size += 101) {
      const std::uint64_t at = place_extent(end, size, 4096);
      const std::uint64_t fewest = (size + 4095) / 4096;
      ASSERT_GE(at, end);
      ASSERT_EQ(at % 16, 0u);
      ASSERT_TRUE(at - end < 16 || (at % 4096 == 0 && at - end <= kMaxExtentPadding)) << end << " " << size;
      ASSERT_LE(pages_touched(at, size, 4096), fewest + 1) << end << " " << size;
      if (4096 - end % 4096 <= kMaxExtentPadding || end % 4096 == 0) {
        ASSERT_EQ(pages_touched(at, size, 4096), fewest) << end << " " << size;
      }
    }
}

}  // namespace
