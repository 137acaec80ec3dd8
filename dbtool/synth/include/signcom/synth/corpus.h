#pragma once
// `synth corpus`: writes the bundled synthetic capture session (BVH + C3D + EAF + weights CSV per
// take, a face-training take and corpus.toml) from the sign descriptions in assets/synth/signs.toml.
// Deterministic: the same seed and sign file give byte-identical files on any machine with the same
// build (own PRNG, fixed formatting).

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::synth {

struct SynthCorpusOptions {
  std::uint64_t seed = 1;
  // The sign description file; empty: "assets/synth/signs.toml" relative to the working directory.
  std::filesystem::path signs_file;
};

struct SynthTakeReport {
  std::string name;               // "take01", ..., "face_training"
  std::uint32_t frames = 0;       // BVH and C3D frames (100 Hz)
  std::uint32_t annotations = 0;  // gloss annotations on RH-gloss
  std::uint32_t dropouts = 0;     // marker samples written invalid (residual -1)
  std::uint32_t swaps = 0;        // stretches where two markers' labels are exchanged
};

struct SynthCorpusReport {
  std::vector<std::filesystem::path> files;              // every file written, in writing order
  std::vector<SynthTakeReport> takes;                    // the signing takes, then the face-training take
  std::uint32_t total_frames = 0;                        // all takes together
  std::map<std::string, std::uint32_t> gloss_instances;  // RH-gloss annotations per gloss, all takes
};

// Writes the corpus into `outdir` (created when missing; existing files of the same names are
// replaced). Errors: not_found / syntax / bad_value for the sign file, io for writes.
Result<SynthCorpusReport> write_sample_corpus(const std::filesystem::path& outdir,
                                              const SynthCorpusOptions& options);

}  // namespace signcom::synth
