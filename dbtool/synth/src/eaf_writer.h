#pragma once
// EAF 3.0 writer of the corpus's annotations. Tiers: RH-gloss and LH-gloss (ALIGNABLE, type
// "gloss"), Face and Gaze (ALIGNABLE, types "nonmanual" and "gaze"), Sentence (ALIGNABLE, type
// "utterance"), Phonetic (REF to RH-gloss, Symbolic_Association, type "phonetic") and GramClass
// (REF to RH-gloss, Symbolic_Association, type "gramclass" with the controlled vocabulary
// "GramClassCV").

#include <string>
#include <vector>

#include "corpus_take.h"

namespace signcom::synth {

// The grammatical classes of the GramClass vocabulary.
std::vector<std::string> gram_classes();

// The EAF document for `annotations` (tiers by name as in TakeAnnotation::tier); `media` names
// the take's BVH, recorded as a linked file.
std::string eaf_text(const std::vector<TakeAnnotation>& annotations, const std::string& media);

}  // namespace signcom::synth
