#include "signcom/anim/memory_motion_source.h"

#include <algorithm>
#include <cmath>

#include "quat4.h"

namespace signcom::anim {
namespace {

// Splits a fractional frame into the two frames around it and the fraction between them.
struct FramePair {
  std::uint32_t f0 = 0, f1 = 0;
  float u = 0.0f;
};
FramePair frame_pair(double frame, std::uint32_t count) {
  const double last = static_cast<double>(count - 1);
  const double f = std::isfinite(frame) ? std::clamp(frame, 0.0, last) : 0.0;
  FramePair p;
  p.f0 = static_cast<std::uint32_t>(std::floor(f));
  p.f1 = std::min(p.f0 + 1, count - 1);
  p.u = static_cast<float>(f - std::floor(f));
  return p;
}

// Asks the cache for `bytes` at `p` (playback reads the frames after the current pair next).
void prefetch_bytes(const void* p, std::size_t bytes) {
  const char* c = static_cast<const char*>(p);
  for (std::size_t o = 0; o < bytes; o += 64) __builtin_prefetch(c + o);
}

// out[j] = slerp(a[j], b[j], u) for the joints listed, four at a time (a short last group repeats
// its last joint).
void slerp_joints(const glm::quat* a, const glm::quat* b, std::span<const std::uint16_t> joints, float u,
                  glm::quat* out) {
  const simd::F4 t = simd::splat(u);
  for (std::size_t k = 0; k < joints.size(); k += 4) {
    const std::size_t last = joints.size() - 1;
    const std::uint16_t j0 = joints[k], j1 = joints[std::min(k + 1, last)],
                        j2 = joints[std::min(k + 2, last)], j3 = joints[std::min(k + 3, last)];
    const simd::Q4 q = simd::slerp(simd::load_quats(&a[j0], &a[j1], &a[j2], &a[j3]),
                                   simd::load_quats(&b[j0], &b[j1], &b[j2], &b[j3]), t);
    simd::store_quats(q, &out[j0], &out[j1], &out[j2], &out[j3]);
  }
}

}  // namespace

std::uint32_t MemoryMotionSource::add(Motion motion, MarkerSet markers) {
  Sequence s;
  s.masks = SkeletonMasks(motion.skeleton);
  s.motion = std::move(motion);
  s.markers = std::move(markers);
  sequences_.push_back(std::move(s));
  return static_cast<std::uint32_t>(sequences_.size() - 1);
}

void MemoryMotionSource::set_unavailable(std::uint32_t sequence, bool unavailable) {
  if (sequence < sequences_.size()) sequences_[sequence].unavailable = unavailable;
}

std::uint32_t MemoryMotionSource::frame_count(std::uint32_t sequence) const {
  return sequence < sequences_.size() ? sequences_[sequence].motion.frame_count : 0;
}

double MemoryMotionSource::frame_rate(std::uint32_t sequence) const {
  if (sequence >= sequences_.size() || !(sequences_[sequence].motion.frame_time > 0.0)) return 0.0;
  return 1.0 / sequences_[sequence].motion.frame_time;
}

bool MemoryMotionSource::sample(std::uint32_t sequence, double frame, PartMask parts, const PoseView& out) {
  if (sequence >= sequences_.size()) return false;
  Sequence& s = sequences_[sequence];
  const Motion& m = s.motion;
  const std::size_t n = m.joint_count();
  if (s.unavailable || m.frame_count == 0 || out.rotations.size() < n || out.translations.size() < n ||
      m.rotations.size() < std::size_t{m.frame_count} * n ||
      m.translations.size() < std::size_t{m.frame_count} * n)
    return false;
  const FramePair fp = frame_pair(frame, m.frame_count);
  const glm::quat* r0 = m.rotations.data() + std::size_t{fp.f0} * n;
  const glm::quat* r1 = m.rotations.data() + std::size_t{fp.f1} * n;
  const glm::vec3* t0 = m.translations.data() + std::size_t{fp.f0} * n;
  const glm::vec3* t1 = m.translations.data() + std::size_t{fp.f1} * n;
  // Playback at up to twice the source rate, and gaze's look-ahead at a third of it, read the next
  // three frames soon.
  const std::uint32_t ahead = std::min<std::uint32_t>(3, m.frame_count - 1 - fp.f1);
  prefetch_bytes(r1 + n, ahead * n * sizeof(glm::quat));
  prefetch_bytes(t1 + n, ahead * n * sizeof(glm::vec3));
  for (int p = 0; p < kBodyPartCount; ++p) {
    if ((parts & part_bit(static_cast<BodyPart>(p))) == 0) continue;
    const std::span<const std::uint16_t> joints = s.masks.joints(static_cast<BodyPart>(p));
    if (fp.u == 0.0f) {
      for (std::uint16_t j : joints) out.rotations[j] = r0[j];
    } else {
      slerp_joints(r0, r1, joints, fp.u, out.rotations.data());
    }
    for (std::uint16_t j : joints)
      if (j < m.animated_translation.size() && m.animated_translation[j])
        out.translations[j] = t0[j] + (t1[j] - t0[j]) * fp.u;
  }
  return true;
}

bool MemoryMotionSource::sample_markers(std::uint32_t sequence, double frame, std::span<glm::vec3> out,
                                        std::span<std::uint8_t> valid) {
  if (sequence >= sequences_.size()) return false;
  const Sequence& s = sequences_[sequence];
  const MarkerSet& ms = s.markers;
  const std::size_t k = ms.marker_count();
  if (s.unavailable || k == 0 || ms.frame_count == 0 || out.size() != k || valid.size() != k ||
      ms.positions.size() < std::size_t{ms.frame_count} * k ||
      ms.valid.size() < std::size_t{ms.frame_count} * k)
    return false;
  // Marker frames are on the motion's frame grid (same rate).
  const FramePair fp = frame_pair(frame, ms.frame_count);
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t a = std::size_t{fp.f0} * k + i, b = std::size_t{fp.f1} * k + i;
    const bool va = ms.valid[a] != 0, vb = ms.valid[b] != 0;
    valid[i] = (va && (vb || fp.u == 0.0f)) ? 1 : 0;
    out[i] = vb ? ms.positions[a] + (ms.positions[b] - ms.positions[a]) * fp.u : ms.positions[a];
  }
  return true;
}

void MemoryMotionSource::prefetch(std::uint32_t, std::uint32_t, std::uint32_t, PartMask) {
  ++prefetch_calls_;
}

}  // namespace signcom::anim
