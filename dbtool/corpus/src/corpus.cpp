// Loading a whole corpus: importers, one shared skeleton, parts, face markers, index entries.

#include "signcom/corpus/corpus.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "corpus_detail.h"
#include "signcom/core/strfmt.h"
#include "signcom/import/bvh.h"
#include "signcom/import/c3d.h"
#include "signcom/import/pose.h"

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

namespace {

// The face markers of a take: those the manifest's Face patterns match (all without patterns); the
// reference marker must be among them. `source` names the marker file.
Result<void> pick_face_markers(Take& take, const Manifest& manifest, const std::string& source,
                               std::vector<Error>& warnings) {
  const MarkerSet& ms = *take.markers;
  for (std::size_t m = 0; m < ms.labels.size(); ++m) {
    bool face = manifest.marker_rules.empty();
    for (const PartRule& r : manifest.marker_rules) face = face || glob_match(r.pattern, ms.labels[m]);
    if (face)
      take.face_markers.push_back(static_cast<std::uint32_t>(m));
    else
      warnings.push_back({ErrorCode::not_found, source,
                          "marker '" + ms.labels[m] + "' matches no Face pattern, not a face marker"});
  }
  bool has_reference = false;
  for (std::uint32_t m : take.face_markers)
    has_reference = has_reference || ms.labels[m] == manifest.reference_marker;
  if (!has_reference)
    return fail(ErrorCode::not_found, source,
                "no face marker '" + manifest.reference_marker + "' ([face] reference_marker) in take '" +
                    take.name + "'");
  return {};
}

float units_per_metre(const Manifest& m) {
  return m.unit == "mm" ? 1000.0f : (m.unit == "m" ? 1.0f : 100.0f);
}

// Solves a pose-format file onto the corpus skeleton; the take gets the motion, the face markers
// and the fit.
Result<void> solve_take(Take& take, const std::filesystem::path& file, const Skeleton& skeleton,
                        const Manifest& manifest, std::vector<Error>& warnings) {
  auto pose = import::read_pose_file(file);
  if (!pose) return std::unexpected(pose.error());
  posesolve::SolveOptions opt;
  opt.rate = manifest.rate;
  opt.units_per_metre = units_per_metre(manifest);
  opt.face_neutral = pose_face_neutral();
  if (manifest.unit != "cm")
    for (auto& n : opt.face_neutral) n.position *= opt.units_per_metre / 100.0f;
  auto solved = posesolve::solve_pose(*pose, skeleton, opt, file.string());
  if (!solved) return std::unexpected(solved.error());
  for (auto& w : solved->warnings) warnings.push_back(std::move(w));
  take.motion = std::move(solved->motion);
  take.pose = file;
  take.fit = solved->fit;
  take.frame_flags = std::move(solved->frame_flags);
  if (solved->face) {
    take.markers = std::move(solved->face);
    take.marker_mm_per_unit = manifest.unit == "mm" ? 1.0 : manifest.unit == "m" ? 1000.0 : 10.0;
    if (auto r = pick_face_markers(take, manifest, file.string(), warnings); !r) return r;
  }
  return {};
}

// `base`, or "base-2", "base-3"... when a take already has the name.
std::string unique_take_name(const std::vector<Take>& takes, const std::string& base) {
  std::string name = base;
  for (int k = 2; std::any_of(takes.begin(), takes.end(), [&](const Take& t) { return t.name == name; }); ++k)
    name = base + "-" + std::to_string(k);
  return name;
}

// Frames [in, out) of `take` as a take of their own: the motion, the per-frame flags and the face
// markers that cover them (marker timing shifted with the cut). The EAF stays behind (its times are
// the whole take's) and so does face_weights: a cut take does not train the face model.
Take cut_take(const Take& take, std::uint32_t in, std::uint32_t out) {
  assert(in < out && out <= take.motion.frame_count);
  Take cut;
  cut.source = take.source;
  cut.pose = take.pose;
  cut.fit = take.fit;
  const std::size_t j = take.motion.joint_count();
  cut.motion.skeleton = take.motion.skeleton;
  cut.motion.frame_time = take.motion.frame_time;
  cut.motion.frame_count = out - in;
  cut.motion.animated_translation = take.motion.animated_translation;
  cut.motion.rotations.assign(take.motion.rotations.begin() + std::ptrdiff_t(in * j),
                              take.motion.rotations.begin() + std::ptrdiff_t(out * j));
  cut.motion.translations.assign(take.motion.translations.begin() + std::ptrdiff_t(in * j),
                                 take.motion.translations.begin() + std::ptrdiff_t(out * j));
  if (!take.frame_flags.empty())
    cut.frame_flags.assign(take.frame_flags.begin() + in, take.frame_flags.begin() + out);
  if (take.markers) {
    const MarkerSet& ms = *take.markers;
    // Marker frame k lies at take frame first + k * step; keep those from just before `in` to just after
    // `out`.
    const double k_in = (in - take.marker_first_frame) / take.marker_frame_step;
    const double k_out = (out - take.marker_first_frame) / take.marker_frame_step;
    const auto lo =
        static_cast<std::uint32_t>(std::clamp(std::floor(k_in) - 1.0, 0.0, double(ms.frame_count)));
    const auto hi =
        static_cast<std::uint32_t>(std::clamp(std::ceil(k_out) + 2.0, double(lo), double(ms.frame_count)));
    MarkerSet m;
    m.labels = ms.labels;
    m.rate = ms.rate;
    m.frame_count = hi - lo;
    const std::size_t n = ms.marker_count();
    m.positions.assign(ms.positions.begin() + std::ptrdiff_t(lo * n),
                       ms.positions.begin() + std::ptrdiff_t(hi * n));
    m.valid.assign(ms.valid.begin() + std::ptrdiff_t(lo * n), ms.valid.begin() + std::ptrdiff_t(hi * n));
    cut.markers = std::move(m);
    cut.face_markers = take.face_markers;
    cut.marker_frame_step = take.marker_frame_step;
    cut.marker_first_frame = take.marker_first_frame + lo * take.marker_frame_step - in;
  }
  return cut;
}

}  // namespace

Result<Corpus> load_corpus(const Manifest& manifest) {
  Corpus corpus;
  corpus.manifest = manifest;
  // The skeleton every take shares: [corpus] skeleton, else the first BVH take's.
  std::filesystem::path skeleton_file = manifest.skeleton;
  for (const TakeSpec& spec : manifest.takes)
    if (skeleton_file.empty() && !spec.bvh.empty()) skeleton_file = spec.bvh;
  if (skeleton_file.empty())
    return fail(ErrorCode::not_found, manifest.path.string(),
                "no skeleton: pose takes and lexicons need [corpus] skeleton = \"file.bvh\" or a BVH take");
  bool have_skeleton = false;
  // Reads skeleton_file's hierarchy as the corpus skeleton, once.
  auto load_skeleton = [&]() -> Result<void> {
    if (have_skeleton) return {};
    auto bvh = import::read_bvh_file(skeleton_file);
    if (!bvh) return std::unexpected(bvh.error());
    corpus.skeleton = bvh->motion.skeleton;
    if (auto r = assign_parts(corpus.skeleton, manifest); !r) return r;
    have_skeleton = true;
    return {};
  };
  if (!manifest.skeleton.empty())
    if (auto r = load_skeleton(); !r) return std::unexpected(r.error());
  for (std::size_t ti = 0; ti < manifest.takes.size(); ++ti) {
    const TakeSpec& spec = manifest.takes[ti];
    Take take;
    take.name = spec.name;
    take.face_weights = spec.face_weights;
    if (spec.bvh.empty()) {
      if (auto r = load_skeleton(); !r) return std::unexpected(r.error());
      if (auto r = solve_take(take, spec.pose, corpus.skeleton, manifest, corpus.warnings); !r)
        return std::unexpected(r.error());
      take.source = spec.pose.string();
    } else {
      auto bvh = import::read_bvh_file(spec.bvh);
      if (!bvh) return std::unexpected(bvh.error());
      if (bvh->truncated)
        corpus.warnings.push_back({ErrorCode::truncated, spec.bvh.string(),
                                   "BVH has " + std::to_string(bvh->motion.frame_count) + " of " +
                                       std::to_string(bvh->frames_announced) + " announced frames"});
      take.motion = std::move(bvh->motion);
      take.source = spec.bvh.string();
      if (std::abs(take.motion.frame_time * manifest.rate - 1.0) > kRateTolerance)
        return fail(ErrorCode::mismatch, spec.bvh.string(),
                    "take '" + spec.name + "' has frame time " + std::to_string(take.motion.frame_time) +
                        " s, expected 1 / " + std::to_string(manifest.rate) + " s ([corpus] rate)");
      if (!have_skeleton) {
        corpus.skeleton = take.motion.skeleton;
        if (auto r = assign_parts(corpus.skeleton, manifest); !r) return std::unexpected(r.error());
        have_skeleton = true;
      } else if (!corpus.skeleton.same_hierarchy(take.motion.skeleton, kOffsetTolerance)) {
        return fail(
            ErrorCode::mismatch, spec.bvh.string(),
            "take '" + spec.name + "' has another hierarchy than " +
                (manifest.skeleton.empty() ? "take '" + manifest.takes[0].name + "'"
                                           : "[corpus] skeleton '" + manifest.skeleton.string() + "'") +
                ": " + first_difference(corpus.skeleton, take.motion.skeleton));
      }
    }
    take.motion.skeleton.parts = corpus.skeleton.parts;

    if (!spec.c3d.empty()) {
      auto c3d = import::read_c3d_file(spec.c3d);
      if (!c3d) return std::unexpected(c3d.error());
      take.markers = std::move(c3d->markers);
      take.marker_mm_per_unit = c3d->units == "cm" ? 10.0 : c3d->units == "m" ? 1000.0 : 1.0;
      take.face_markers.clear();
      if (auto r = pick_face_markers(take, manifest, spec.c3d.string(), corpus.warnings); !r)
        return std::unexpected(r.error());
      const MarkerSet& ms = *take.markers;
      if (!(ms.rate > 0.0))
        return fail(ErrorCode::bad_value, spec.c3d.string(),
                    "marker rate " + std::to_string(ms.rate) + ", expected > 0");
      take.marker_first_frame = spec.c3d_offset / take.motion.frame_time;
      take.marker_frame_step = 1.0 / (ms.rate * take.motion.frame_time);
    }

    auto eaf = import::read_eaf_file(spec.eaf);
    if (!eaf) return std::unexpected(eaf.error());
    take.eaf = std::move(*eaf);
    auto entries =
        index_entries(take.eaf, spec.eaf.string(), manifest, static_cast<std::uint32_t>(corpus.takes.size()),
                      spec.eaf_offset, take.motion.frame_time, take.motion.frame_count, corpus.warnings);
    if (!entries) return std::unexpected(entries.error());
    if (!spec.pack) {
      if (!take.markers || spec.face_weights.empty())
        return fail(ErrorCode::bad_value, manifest.where(spec.at),
                    "take '" + spec.name + "' has pack = false but no " +
                        (take.markers ? "face_weights" : "c3d") +
                        ", expected a face-training take (c3d and face_weights): it is not packed");
      corpus.training_takes.push_back(std::move(take));
      continue;
    }
    if (spec.glosses.empty()) {
      for (auto& e : *entries) corpus.entries.push_back(std::move(e));
      corpus.takes.push_back(std::move(take));
      continue;
    }
    // `glosses`: each annotation of these glosses becomes a sequence of its own; the rest is left out.
    for (const std::string& g : spec.glosses)
      if (std::none_of(entries->begin(), entries->end(),
                       [&](const index::IndexEntry& e) { return e.gloss == g; }))
        return fail(ErrorCode::not_found, manifest.where(spec.glosses_at),
                    "take '" + spec.name + "' has no annotation '" + g + "' on its gloss tiers (" +
                        spec.eaf.string() + "), expected every gloss of 'glosses' to be annotated");
    for (index::IndexEntry& e : *entries) {
      if (std::find(spec.glosses.begin(), spec.glosses.end(), e.gloss) == spec.glosses.end()) continue;
      Take cut = cut_take(take, e.frame_in, e.frame_out);
      cut.name = unique_take_name(corpus.takes, spec.name + "/" + e.gloss);
      e.sequence = static_cast<std::uint32_t>(corpus.takes.size());
      e.frame_out -= e.frame_in;
      e.frame_in = 0;
      corpus.entries.push_back(std::move(e));
      corpus.takes.push_back(std::move(cut));
    }
  }

  // Lexicons: each index.csv row is one sign, one take, one index entry.
  for (const LexiconSpec& lex : manifest.lexicons) {
    if (auto r = load_skeleton(); !r) return std::unexpected(r.error());
    auto rows = detail::read_lexicon_index(lex);
    if (!rows) return std::unexpected(rows.error());
    std::uint32_t clamped = 0;
    for (const detail::LexiconRow& row : *rows) {
      Take take;
      // Named by the lexicon's folder and the gloss ("sgg/ESSEN"; "sgg/ESSEN-2" for a second row).
      take.name = unique_take_name(corpus.takes, lex.dir.filename().string() + "/" + row.gloss);
      take.source = row.where;
      if (auto r = solve_take(take, row.path, corpus.skeleton, manifest, corpus.warnings); !r) {
        // A row whose file holds no usable sign (no hand points) is skipped with a warning; a file
        // that cannot be read is an error.
        if (r.error().code != ErrorCode::not_found) return std::unexpected(r.error());
        corpus.warnings.push_back({ErrorCode::not_found, row.where, "row skipped: " + r.error().to_string()});
        continue;
      }
      take.motion.skeleton.parts = corpus.skeleton.parts;
      const std::uint32_t n = take.motion.frame_count;
      auto frame_at = [&](double ms) {
        return static_cast<std::uint32_t>(std::lround(ms / 1000.0 / take.motion.frame_time));
      };
      std::uint32_t in = 0, out = n;
      if (row.start_ms > 0.0 || row.end_ms > 0.0) {
        in = std::min(frame_at(row.start_ms), n);
        out = std::min(frame_at(row.end_ms), n);
        if (frame_at(row.end_ms) > n) ++clamped;
      }
      if (out <= in)
        return fail(
            ErrorCode::out_of_bounds, row.where,
            strfmt("start {} ms, end {} ms lie outside the file's {} frames at {} fps, expected a range "
                   "inside it (or 0,0 for the whole file)",
                   row.start_ms, row.end_ms, n, manifest.rate));
      index::IndexEntry e;
      e.gloss = row.gloss;
      e.sequence = static_cast<std::uint32_t>(corpus.takes.size());
      e.frame_in = in;
      e.frame_out = out;
      e.parts = lex.parts;
      e.tier = "lexicon";
      if (!row.words.empty()) e.fields.emplace_back("words", row.words);
      corpus.entries.push_back(std::move(e));
      corpus.takes.push_back(std::move(take));
    }
    if (clamped > 0)
      corpus.warnings.push_back(
          {ErrorCode::out_of_bounds, (lex.dir / "index.csv").string(),
           strfmt("{} row(s) end after their file; clamped to the file's end", clamped)});
  }
  if (corpus.takes.empty())
    return fail(ErrorCode::not_found, manifest.path.string(), "no take and no lexicon row to pack");
  return corpus;
}

Result<index::GlossIndex> build_index(const Corpus& corpus) {
  index::GlossIndexBuilder b;
  for (const auto& e : corpus.entries) b.add(e);
  return b.build();
}

}  // namespace signcom::corpus
