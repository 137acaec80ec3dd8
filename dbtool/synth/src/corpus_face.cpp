// Face markers of a take: each of the rig's 43 sites deformed by the frame's blendshape weights
// (face_rig: nonlinear), carried by the Head joint's world transform, in millimetres; then capture
// artefacts: noise with a slow drift, a few dropouts (residual -1) and a few label swaps between
// neighbouring markers ("marker inversions").

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "corpus_take.h"
#include "signcom/synth/face_rig.h"

namespace signcom::synth {

void add_face_markers(TakeData& take, CorpusRng& rng) {
  const Motion& mo = take.motion;
  const Skeleton& sk = mo.skeleton;
  const auto sites = face_marker_sites();
  const std::size_t nm = sites.size();
  const std::size_t nj = sk.joint_count();
  const int head = sk.find("Head");
  std::vector<int> chain;  // root .. Head
  for (int j = head; j >= 0; j = sk.parents[static_cast<std::size_t>(j)]) chain.insert(chain.begin(), j);

  MarkerSet& ms = take.markers;
  ms.labels.clear();
  for (const FaceMarkerSite& s : sites) ms.labels.emplace_back(s.name);
  ms.rate = kCorpusRate;
  ms.frame_count = mo.frame_count;
  ms.positions.assign(std::size_t{mo.frame_count} * nm, glm::vec3(0.0f));
  ms.valid.assign(std::size_t{mo.frame_count} * nm, 1);
  take.residuals.assign(std::size_t{mo.frame_count} * nm, 0.4f);
  std::vector<glm::vec3> drift(nm, glm::vec3(0.0f));
  for (std::uint32_t f = 0; f < mo.frame_count; ++f) {
    glm::quat r(1, 0, 0, 0);
    glm::vec3 p(0.0f);
    for (int j : chain) {
      const std::size_t k = std::size_t{f} * nj + static_cast<std::size_t>(j);
      p += r * mo.translations[k];
      r = r * mo.rotations[k];
    }
    const std::span<const float> w(take.weights.data() + std::size_t{f} * kArkitBlendshapeCount,
                                   kArkitBlendshapeCount);
    for (std::size_t m = 0; m < nm; ++m) {
      drift[m] = 0.98f * drift[m] + 0.02f * glm::vec3(rng.gauss(), rng.gauss(), rng.gauss()) * 0.6f;
      const glm::vec3 local = deform_face_point(sites[m].neutral, w);
      const glm::vec3 world_mm = (p + r * local) * 10.0f;
      ms.positions[std::size_t{f} * nm + m] =
          world_mm + drift[m] + glm::vec3(rng.gauss(), rng.gauss(), rng.gauss()) * 0.15f;
    }
  }
  if (mo.frame_count < 200 || nm < 3) return;
  // Label swaps: a marker and its nearest neighbour exchange labels for 20-80 frames.
  for (int s = 0; s < 3; ++s) {
    const std::size_t a = 1 + rng.below(static_cast<std::uint32_t>(nm - 1));
    std::size_t b = a;
    float best = 1e9f;
    for (std::size_t m = 1; m < nm; ++m) {
      const float d = glm::length(sites[m].neutral - sites[a].neutral);
      if (m != a && d < best) {
        best = d;
        b = m;
      }
    }
    const std::uint32_t len = 20 + rng.below(61);
    const std::uint32_t f0 = rng.below(mo.frame_count - len);
    for (std::uint32_t f = f0; f < f0 + len; ++f)
      std::swap(ms.positions[std::size_t{f} * nm + a], ms.positions[std::size_t{f} * nm + b]);
    ++take.swaps;
  }
  // Dropouts: a marker (never the UpperNose reference) is lost for 5-40 frames.
  const int runs = 6 + static_cast<int>(rng.below(4));
  for (int d = 0; d < runs; ++d) {
    const std::size_t m = 1 + rng.below(static_cast<std::uint32_t>(nm - 1));
    const std::uint32_t len = 5 + rng.below(36);
    const std::uint32_t f0 = rng.below(mo.frame_count - len);
    for (std::uint32_t f = f0; f < f0 + len; ++f) {
      const std::size_t k = std::size_t{f} * nm + m;
      if (ms.valid[k] == 0) continue;
      ms.valid[k] = 0;
      ms.positions[k] = glm::vec3(0.0f);
      take.residuals[k] = -1.0f;
      ++take.dropouts;
    }
  }
}

}  // namespace signcom::synth
