// Loading a whole corpus: importers, one shared skeleton, parts, face markers, index entries.

#include "signcom/corpus/corpus.h"

#include <cmath>

#include "signcom/import/bvh.h"
#include "signcom/import/c3d.h"

namespace signcom::corpus {
namespace {

// Offsets of the same calibrated skeleton agree to well under a tenth of a millimetre.
constexpr float kOffsetTolerance = 1e-3f;
// |frame_time * rate - 1| above this is a different rate.
constexpr double kRateTolerance = 1e-3;

// The first difference between two hierarchies, in words.
std::string first_difference(const Skeleton& a, const Skeleton& b) {
  const std::size_t n = std::min(a.joint_count(), b.joint_count());
  for (std::size_t i = 0; i < n; ++i) {
    if (a.names[i] != b.names[i])
      return "joint " + std::to_string(i) + " is '" + b.names[i] + "', expected '" + a.names[i] + "'";
    if (a.parents[i] != b.parents[i])
      return "joint '" + a.names[i] + "' has parent " + std::to_string(b.parents[i]) + ", expected " +
             std::to_string(a.parents[i]);
    if (glm::length(a.offsets[i] - b.offsets[i]) > kOffsetTolerance)
      return "joint '" + a.names[i] + "' has a different offset";
  }
  if (a.joint_count() != b.joint_count())
    return std::to_string(b.joint_count()) + " joints, expected " + std::to_string(a.joint_count()) +
           (n < b.joint_count() ? " (first extra joint '" + b.names[n] + "')"
                                : " (first missing joint '" + a.names[n] + "')");
  return std::to_string(b.end_sites.size()) + " end sites or their parents differ from the first take's " +
         std::to_string(a.end_sites.size());
}

}  // namespace

Result<void> assign_parts(Skeleton& skeleton, const Manifest& manifest) {
  skeleton.parts.assign(skeleton.joint_count(), BodyPart::LowerBody);
  std::string unmatched;
  std::size_t unmatched_count = 0;
  for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
    bool found = false;
    for (const PartRule& r : manifest.joint_rules)
      if (glob_match(r.pattern, skeleton.names[j])) {
        skeleton.parts[j] = r.part;
        found = true;
        break;
      }
    if (!found) {
      unmatched += (unmatched.empty() ? "'" : ", '") + skeleton.names[j] + "'";
      ++unmatched_count;
    }
  }
  if (unmatched_count > 0)
    return fail(ErrorCode::not_found, manifest.path.string(),
                std::to_string(unmatched_count) + " joint(s) match no [[parts]] pattern: " + unmatched +
                    "; expected every joint to get a body part");
  return {};
}

Result<Corpus> load_corpus(const Manifest& manifest) {
  Corpus corpus;
  corpus.manifest = manifest;
  for (std::size_t ti = 0; ti < manifest.takes.size(); ++ti) {
    const TakeSpec& spec = manifest.takes[ti];
    Take take;
    take.name = spec.name;
    take.face_weights = spec.face_weights;

    auto bvh = import::read_bvh_file(spec.bvh);
    if (!bvh) return std::unexpected(bvh.error());
    if (bvh->truncated)
      corpus.warnings.push_back({ErrorCode::truncated, spec.bvh.string(),
                                 "BVH has " + std::to_string(bvh->motion.frame_count) + " of " +
                                     std::to_string(bvh->frames_announced) + " announced frames"});
    take.motion = std::move(bvh->motion);
    if (std::abs(take.motion.frame_time * manifest.rate - 1.0) > kRateTolerance)
      return fail(ErrorCode::mismatch, spec.bvh.string(),
                  "take '" + spec.name + "' has frame time " + std::to_string(take.motion.frame_time) +
                      " s, expected 1 / " + std::to_string(manifest.rate) + " s ([corpus] rate)");
    if (ti == 0) {
      corpus.skeleton = take.motion.skeleton;
      if (auto r = assign_parts(corpus.skeleton, manifest); !r) return std::unexpected(r.error());
    } else if (!corpus.skeleton.same_hierarchy(take.motion.skeleton, kOffsetTolerance)) {
      return fail(ErrorCode::mismatch, spec.bvh.string(),
                  "take '" + spec.name + "' has another hierarchy than take '" + manifest.takes[0].name +
                      "': " + first_difference(corpus.skeleton, take.motion.skeleton));
    }
    take.motion.skeleton.parts = corpus.skeleton.parts;

    if (!spec.c3d.empty()) {
      auto c3d = import::read_c3d_file(spec.c3d);
      if (!c3d) return std::unexpected(c3d.error());
      take.markers = std::move(c3d->markers);
      const MarkerSet& ms = *take.markers;
      for (std::size_t m = 0; m < ms.labels.size(); ++m) {
        bool face = manifest.marker_rules.empty();
        for (const PartRule& r : manifest.marker_rules) face = face || glob_match(r.pattern, ms.labels[m]);
        if (face)
          take.face_markers.push_back(static_cast<std::uint32_t>(m));
        else
          corpus.warnings.push_back({ErrorCode::not_found, spec.c3d.string(),
                                     "marker '" + ms.labels[m] + "' matches no Face pattern, not a face marker"});
      }
      bool has_reference = false;
      for (std::uint32_t m : take.face_markers) has_reference = has_reference || ms.labels[m] == manifest.reference_marker;
      if (!has_reference)
        return fail(ErrorCode::not_found, spec.c3d.string(),
                    "no face marker '" + manifest.reference_marker + "' ([face] reference_marker) in take '" +
                        spec.name + "'");
      if (!(ms.rate > 0.0))
        return fail(ErrorCode::bad_value, spec.c3d.string(), "marker rate " + std::to_string(ms.rate) + ", expected > 0");
      take.marker_first_frame = spec.c3d_offset / take.motion.frame_time;
      take.marker_frame_step = 1.0 / (ms.rate * take.motion.frame_time);
    }

    auto eaf = import::read_eaf_file(spec.eaf);
    if (!eaf) return std::unexpected(eaf.error());
    take.eaf = std::move(*eaf);
    auto entries = index_entries(take.eaf, spec.eaf.string(), manifest, static_cast<std::uint32_t>(ti),
                                 spec.eaf_offset, take.motion.frame_time, take.motion.frame_count, corpus.warnings);
    if (!entries) return std::unexpected(entries.error());
    for (auto& e : *entries) corpus.entries.push_back(std::move(e));
    corpus.takes.push_back(std::move(take));
  }
  return corpus;
}

Result<index::GlossIndex> build_index(const Corpus& corpus) {
  index::GlossIndexBuilder b;
  for (const auto& e : corpus.entries) b.add(e);
  return b.build();
}

}  // namespace signcom::corpus
