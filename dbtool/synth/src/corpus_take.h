#pragma once
// One synthesized take: body motion, the blendshape weights that drive the face, face markers and
// the annotations, before they are written as BVH / CSV / C3D / EAF.

#include <cstdint>
#include <string>
#include <vector>

#include "corpus_rng.h"
#include "corpus_story.h"
#include "sign_lexicon.h"
#include "signcom/core/motion.h"

namespace signcom::synth {

inline constexpr double kCorpusRate = 100.0;

// An interval on one EAF tier; times in milliseconds.
struct TakeAnnotation {
  std::string tier;
  std::int64_t start_ms = 0, end_ms = 0;
  std::string value;
  std::string phonetic;    // RH-gloss only: the Phonetic tier's value
  std::string gram_class;  // RH-gloss only: the GramClass tier's value
};

struct TakeData {
  std::string name;
  Motion motion;
  std::vector<float> weights;               // frame-major, kArkitBlendshapeCount per frame
  MarkerSet markers;                        // face markers, mm, world frame
  std::vector<float> residuals;             // per sample; -1 where invalid
  std::uint32_t dropouts = 0;               // invalid samples
  std::uint32_t swaps = 0;                  // label-swap stretches
  std::vector<TakeAnnotation> annotations;  // sorted by tier then start
};

// Synthesizes a signing take from parsed utterances (all glosses must be in `lex`).
Result<TakeData> synthesize_take(const SignLexicon& lex, const std::string& name,
                                 const std::vector<StoryUtterance>& utterances, CorpusRng& rng);

// Synthesizes the face-training take: idle body; a solo pass (each blendshape alone to a peak in
// [0.6, 1] and back) then varied combinations, including `lex`'s expressions, eye looks and blinks.
TakeData synthesize_face_training_take(const SignLexicon& lex, const std::string& name, float seconds,
                                       CorpusRng& rng);

// Face markers of `take` from its motion and weights: the face rig's nonlinear deformation, the
// head's transform, then capture artefacts (noise, dropouts, label swaps).
void add_face_markers(TakeData& take, CorpusRng& rng);

}  // namespace signcom::synth
