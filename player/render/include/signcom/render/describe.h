#pragma once
// What an avatar offers the player, in words (signcom-player --describe-avatar): its format, the
// convention its bones were found by and each canonical bone's node, the bones it lacks, how the
// corpus's joints map onto it, its facing, and how the face model's blendshapes reach its morph
// targets (FaceBinding's scheme and rules).

#include <span>
#include <string>

#include "signcom/core/skeleton.h"
#include "signcom/render/avatar.h"

namespace signcom::render {

// `corpus` may be null (no pack: the corpus mapping is not shown); `face_names` may be empty (no
// face model: the face mapping is not shown).
std::string describe_avatar(const Avatar& avatar, const Skeleton* corpus,
                            std::span<const std::string> face_names);

}  // namespace signcom::render
