#pragma once
// A whole corpus in memory: every take's motion, face markers and annotations read through the
// importers, one shared skeleton with its body parts assigned from the manifest, and the semantic
// index entries (one per gloss annotation) on each take's BVH frame grid. Nothing is resampled:
// EAF milliseconds and C3D frames are only mapped onto BVH frames with the manifest's offsets.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/core/motion.h"
#include "signcom/corpus/manifest.h"
#include "signcom/import/eaf.h"
#include "signcom/index/gloss_index.h"
#include "signcom/posesolve/solver.h"

namespace signcom::corpus {

struct Take {
  std::string name;
  Motion motion;                     // skeleton.parts assigned
  std::optional<MarkerSet> markers;  // present when the take names a C3D file
  // Millimetres per unit of the marker positions: the C3D's POINT:UNITS ("mm" when absent), or the
  // manifest's unit for markers solved from a pose file.
  double marker_mm_per_unit = 1.0;
  // Indices into markers->labels of the face markers ([[parts]] with part = "Face"; every marker
  // when the manifest has no Face patterns). Empty without markers.
  std::vector<std::uint32_t> face_markers;
  // C3D frame k lies at BVH frame marker_first_frame + k * marker_frame_step (not rounded).
  double marker_first_frame = 0.0;
  double marker_frame_step = 1.0;
  import::EafFile eaf;
  std::filesystem::path face_weights;  // from the manifest, unread (face issue)
  // Takes solved from keypoints ([[take]] pose = ..., [[lexicon]] rows): the file, the solver's fit
  // and its per-frame flags (posesolve::FrameFlag); `source` is "index.csv:LINE" for a lexicon row.
  std::filesystem::path pose;
  std::string source;
  std::optional<posesolve::FitReport> fit;
  std::vector<std::uint8_t> frame_flags;
};

struct Corpus {
  Manifest manifest;
  Skeleton skeleton;  // shared by every take, parts assigned
  std::vector<Take> takes;
  // [[take]] pack = false: read for the face model's training only; not packed, not indexed.
  std::vector<Take> training_takes;
  // One per gloss annotation; `sequence` is the take's index in `takes`.
  std::vector<index::IndexEntry> entries;
  // Things accepted but worth telling (annotations clamped to their take, empty glosses skipped,
  // field annotations attached to no gloss, markers matching no Face pattern).
  std::vector<Error> warnings;
};

// Gives every joint of `skeleton` the part of the first manifest joint rule its name matches.
// not_found (where = the manifest) naming every joint no rule matches.
Result<void> assign_parts(Skeleton& skeleton, const Manifest& manifest);

// The index entries of one take's annotations: each annotation of a [[tiers.gloss]] tier becomes
// an entry with frames [round(t_in / frame_time), round(t_out / frame_time)) (at least one frame),
// t = ms / 1000 + eaf_offset, clamped to [0, frame_count) with a warning when it sticks out, an
// out_of_bounds error when it lies wholly outside. Field tiers add their values as fields
// (docs/manifest.md). not_found when a manifest tier is missing from the EAF. `eaf_source` names the
// EAF in errors.
Result<std::vector<index::IndexEntry>> index_entries(const import::EafFile& eaf, std::string_view eaf_source,
                                                     const Manifest& manifest, std::uint32_t sequence,
                                                     double eaf_offset, double frame_time,
                                                     std::uint32_t frame_count, std::vector<Error>& warnings);

// The face the pose solver lays a signer's expression onto: the project's face rig neutral (the
// sites the sample pack's face model is trained on), in the Head joint's frame, centimetres.
std::vector<posesolve::FaceNeutral> pose_face_neutral();

// Reads every take (BVH or pose, optional C3D, EAF) and every [[lexicon]] row (solved onto the
// skeleton: [corpus] skeleton, else the first BVH take's), checks the takes share one hierarchy (mismatch
// naming the take and the first differing joint) and the manifest's rate, assigns parts and builds the index
// entries. Errors of the importers pass through unchanged.
Result<Corpus> load_corpus(const Manifest& manifest);

// The semantic index of a loaded corpus.
Result<index::GlossIndex> build_index(const Corpus& corpus);

}  // namespace signcom::corpus
