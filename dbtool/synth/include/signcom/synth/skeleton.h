#pragma once
// The sample corpus's humanoid skeleton, shared by `synth corpus` and `synth avatar`.
// Units: centimetres; Y up; the signer faces +Z; bind pose is a T-pose (arms along +-X).
// Naming convention (documented in docs/corpus.md): Hips, Spine, Spine1, Spine2, Neck, Head,
// LeftEye/RightEye, Left/Right + Shoulder (clavicle), Arm, ForeArm, Hand, then per finger
// Left/Right + Hand + Thumb|Index|Middle|Ring|Pinky + 0 (metacarpal, where used) 1 2 3, legs
// UpLeg, Leg, Foot, ToeBase. Parts are assigned (Skeleton::parts) as the manifest would.

#include "signcom/core/skeleton.h"

namespace signcom::synth {

Skeleton make_signer_skeleton();

}  // namespace signcom::synth
