// Occurrences of glosses and their boundary features, from one decode of the pack at load.

#include "signcom/plan/occurrences.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace signcom::plan {
namespace {

// Decoded local pose of a whole sequence: rotations and translations, frame-major.
struct SequencePose {
  std::vector<glm::quat> rot;
  std::vector<glm::vec3> trans;
  std::vector<std::uint8_t> bad;  // per frame: 1 when a fragment covering it failed
};

SequencePose decode_sequence(const pack::PackReader& pack, std::uint32_t seq,
                             std::vector<std::string>& warnings) {
  const Skeleton& sk = pack.skeleton();
  const std::size_t nj = sk.joint_count();
  const pack::SequenceInfo& info = pack.sequences()[seq];
  SequencePose p;
  p.rot.assign(std::size_t{info.frame_count} * nj, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  p.trans.resize(std::size_t{info.frame_count} * nj);
  for (std::uint32_t f = 0; f < info.frame_count; ++f)
    std::copy(sk.offsets.begin(), sk.offsets.end(),
              p.trans.begin() + static_cast<std::ptrdiff_t>(std::size_t{f} * nj));
  p.bad.assign(info.frame_count, 0);
  const pack::PackReader::MaxShape max = pack.max_fragment_shape();
  std::vector<glm::quat> rot(max.rotations);
  std::vector<glm::vec3> trans(max.translations);
  for (int pi = 0; pi < kBodyPartCount; ++pi) {
    const auto part = static_cast<BodyPart>(pi);
    if (part == BodyPart::Face) {
      // Face fragments are not decoded here (no features), but a face record the reader found
      // damaged at open would play as a frozen face: its frames count as bad too. The reader's
      // caller reports damaged records (PackReader::damaged_fragments()), so no warning here.
      const auto frags = pack.fragments(seq, part);
      for (const pack::FragmentInfo& fi : frags)
        if (fi.damaged)
          for (std::uint32_t f = fi.first_frame;
               f < std::min(info.frame_count, fi.first_frame + fi.frame_count); ++f)
            p.bad[f] = 1;
      continue;
    }
    const auto joints = pack.part_joints(part);
    const auto translated = pack.part_translated_joints(part);
    const auto frags = pack.fragments(seq, part);
    for (std::uint32_t k = 0; k < frags.size(); ++k) {
      const pack::FragmentInfo& fi = frags[k];
      pack::FragmentView view = pack.fragment_shape(info.part_first[static_cast<std::size_t>(pi)] + k);
      view.rotations = std::span<glm::quat>(rot).first(std::size_t{view.frame_count} * view.joint_count);
      view.translations =
          std::span<glm::vec3>(trans).first(std::size_t{view.frame_count} * view.translated_count);
      const std::uint32_t last = std::min(info.frame_count, fi.first_frame + fi.frame_count);
      auto ok = pack.decode_fragment(seq, part, k, view);
      if (!ok) {
        // A record damaged at open is reported by the reader's caller, once; a payload only here.
        if (!fi.damaged) warnings.push_back(ok.error().to_string());
        for (std::uint32_t f = fi.first_frame; f < last; ++f) p.bad[f] = 1;
        continue;
      }
      for (std::uint32_t f = fi.first_frame; f < last; ++f) {
        const std::size_t lf = f - fi.first_frame;
        for (std::size_t j = 0; j < joints.size() && j < view.joint_count; ++j)
          p.rot[std::size_t{f} * nj + joints[j]] = rot[lf * view.joint_count + j];
        for (std::size_t t = 0; t < translated.size() && t < view.translated_count; ++t)
          p.trans[std::size_t{f} * nj + translated[t]] = trans[lf * view.translated_count + t];
      }
    }
  }
  return p;
}

bool is_reversed(const index::GlossIndex& index, const index::MotionId& m) {
  const auto ph = index.field_value(m, "phonetic");
  return ph && (*ph == "reversed" || ph->ends_with(" reversed"));
}

}  // namespace

std::span<const Occurrence> OccurrenceTable::of_gloss(std::uint32_t g) const {
  if (g + 1 >= gloss_first_.size()) return {};
  return std::span<const Occurrence>(occurrences_)
      .subspan(gloss_first_[g], gloss_first_[g + 1] - gloss_first_[g]);
}

Boundary OccurrenceTable::boundary(const Occurrence& o, bool at_end, bool reverse) const {
  const std::size_t n = joints_.size();
  // Played backwards, the start is the recorded end and velocities change sign.
  const bool recorded_end = at_end != reverse;
  const std::size_t base = o.feature_offset + (recorded_end ? 2 * n : 0);
  Boundary b;
  b.position = std::span<const glm::vec3>(features_).subspan(base, n);
  b.velocity = std::span<const glm::vec3>(features_).subspan(base + n, n);
  b.negate_velocity = reverse;
  return b;
}

Result<OccurrenceTable> OccurrenceTable::build(const pack::PackReader& pack, const index::GlossIndex& index) {
  OccurrenceTable t;
  const Skeleton& sk = pack.skeleton();
  const std::size_t nj = sk.joint_count();
  // Feature joints and wrists.
  auto side_joints = [&](PartMask mask, std::string_view wrist_name, std::uint32_t& wrist) {
    const std::uint32_t first = static_cast<std::uint32_t>(t.joints_.size());
    int wrist_joint = sk.find(wrist_name);
    int last_upper = -1;
    for (std::size_t j = 0; j < nj; ++j) {
      if ((part_bit(sk.parts[j]) & mask) == 0) continue;
      if (sk.parts[j] == BodyPart::RightUpper || sk.parts[j] == BodyPart::LeftUpper)
        last_upper = static_cast<int>(j);
      t.joints_.push_back(static_cast<std::uint16_t>(j));
    }
    if (wrist_joint < 0 || (part_bit(sk.parts[static_cast<std::size_t>(wrist_joint)]) & mask) == 0)
      wrist_joint = last_upper;
    wrist = first;
    for (std::uint32_t k = first; k < t.joints_.size(); ++k)
      if (t.joints_[k] == wrist_joint) wrist = k;
  };
  side_joints(kRightHandMask, "RightHand", t.right_wrist_);
  t.right_count_ = static_cast<std::uint32_t>(t.joints_.size());
  side_joints(kLeftHandMask, "LeftHand", t.left_wrist_);
  const std::size_t nf = t.joints_.size();

  // Occurrences: per gloss, consecutive motions of one sequence whose ranges overlap.
  const auto all = index.motions();
  t.gloss_first_.assign(index.gloss_count() + 1, 0);
  for (std::uint32_t g = 0; g < index.gloss_count(); ++g) {
    t.gloss_first_[g] = static_cast<std::uint32_t>(t.occurrences_.size());
    std::uint32_t instance = 0;
    for (const index::MotionId& m : index.motions_of(g)) {
      const auto mi = static_cast<std::uint32_t>(&m - all.data());
      if (m.sequence >= pack.sequences().size() || m.frame_out > pack.sequences()[m.sequence].frame_count) {
        t.warnings_.push_back("motion " + std::to_string(mi) + " of '" + std::string(index.gloss_name(g)) +
                              "' lies outside its sequence: skipped");
        continue;
      }
      Occurrence* last = t.occurrences_.size() > t.gloss_first_[g] ? &t.occurrences_.back() : nullptr;
      if (last && last->sequence == m.sequence && m.frame_in < last->frame_out &&
          last->motion_first + last->motion_count == mi) {
        last->frame_out = std::max(last->frame_out, m.frame_out);
        last->tier_parts |= m.parts;
        ++last->motion_count;
      } else {
        Occurrence o;
        o.gloss = g;
        o.sequence = m.sequence;
        o.frame_in = m.frame_in;
        o.frame_out = m.frame_out;
        o.tier_parts = m.parts;
        o.instance = instance++;
        o.motion_first = mi;
        o.motion_count = 1;
        t.occurrences_.push_back(o);
        last = &t.occurrences_.back();
      }
      if ((m.parts & kRightHandMask) != 0 || last->face.empty()) {
        if (auto f = index.field_value(m, "face")) last->face = std::string(*f);
        last->recorded_reversed = last->recorded_reversed || is_reversed(index, m);
      }
    }
  }
  t.gloss_first_[index.gloss_count()] = static_cast<std::uint32_t>(t.occurrences_.size());

  // Features, one sequence at a time.
  t.features_.assign(t.occurrences_.size() * 4 * nf, glm::vec3(0.0f));
  std::vector<glm::vec3> model(nj + sk.end_sites.size());
  for (std::uint32_t seq = 0; seq < pack.sequences().size(); ++seq) {
    bool used = false;
    for (const Occurrence& o : t.occurrences_) used = used || o.sequence == seq;
    if (!used) continue;
    SequencePose pose = decode_sequence(pack, seq, t.warnings_);
    const pack::SequenceInfo& info = pack.sequences()[seq];
    const double rate = info.rate > 0.0 ? info.rate : 100.0;
    // Root-relative model-space positions of the feature joints, every frame.
    std::vector<glm::vec3> pos(std::size_t{info.frame_count} * nf);
    for (std::uint32_t f = 0; f < info.frame_count; ++f) {
      const std::size_t b = std::size_t{f} * nj;
      pose.rot[b] = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
      pose.trans[b] = glm::vec3(0.0f);
      model_space_positions(sk, std::span(pose.rot).subspan(b, nj), std::span(pose.trans).subspan(b, nj),
                            model);
      for (std::size_t k = 0; k < nf; ++k) pos[std::size_t{f} * nf + k] = model[t.joints_[k]];
    }
    auto at = [&](std::uint32_t f, std::size_t k) { return pos[std::size_t{f} * nf + k]; };
    for (std::size_t oi = 0; oi < t.occurrences_.size(); ++oi) {
      Occurrence& o = t.occurrences_[oi];
      if (o.sequence != seq) continue;
      o.feature_offset = static_cast<std::uint32_t>(oi * 4 * nf);
      o.features_ok = true;
      for (std::uint32_t f = o.frame_in; f < o.frame_out; ++f)
        o.features_ok = o.features_ok && pose.bad[f] == 0;
      const std::size_t kend = o.two_handed() ? nf : t.right_count_;
      // Speed of the fastest concerned joint from frame f to f + 1.
      const std::uint32_t n = o.frame_count();
      std::vector<float> speed(n > 1 ? n - 1 : 0, 0.0f);
      for (std::uint32_t i = 0; i + 1 < n; ++i) {
        // Over kSpeedWindow frames on either side (clamped to the sequence), so that capture jitter
        // does not read as motion.
        const std::uint32_t f = o.frame_in + i;
        const std::uint32_t fa = f >= kSpeedWindow ? f - kSpeedWindow : 0u;
        const std::uint32_t fb = std::min(info.frame_count - 1, f + 1 + kSpeedWindow);
        float s = 0.0f;
        for (std::size_t k = 0; k < kend; ++k) s = std::max(s, glm::length(at(fb, k) - at(fa, k)));
        speed[i] = s * static_cast<float>(rate) / static_cast<float>(std::max(1u, fb - fa));
        o.peak_speed = std::max(o.peak_speed, speed[i]);
      }
      const float still = std::max(kHoldSpeedFloor, kHoldSpeedFraction * o.peak_speed);
      const auto max_trim = static_cast<std::uint32_t>(kMaxTrimFraction * n);
      std::uint32_t a = 0;
      while (a < speed.size() && speed[a] < still) ++a;
      std::uint32_t e = 0;
      while (e < speed.size() && speed[speed.size() - 1 - e] < still) ++e;
      o.trim_in = std::min(max_trim, a > kHoldMargin ? a - kHoldMargin : 0u);
      o.trim_out = std::min(max_trim, e > kHoldMargin ? e - kHoldMargin : 0u);
      const std::uint32_t first = o.frame_in + o.trim_in, last = o.frame_out - 1 - o.trim_out;
      auto write = [&](std::uint32_t f, std::size_t block) {
        const std::uint32_t f0 = f > 0 ? f - 1 : f, f1 = f + 1 < info.frame_count ? f + 1 : f;
        const float dt = static_cast<float>((f1 - f0) / rate);
        for (std::size_t k = 0; k < nf; ++k) {
          t.features_[o.feature_offset + block * nf + k] = at(f, k);
          t.features_[o.feature_offset + (block + 1) * nf + k] =
              dt > 0.0f ? (at(f1, k) - at(f0, k)) / dt : glm::vec3(0.0f);
        }
      };
      write(first, 0);
      write(last, 2);
    }
  }
  return t;
}

}  // namespace signcom::plan
