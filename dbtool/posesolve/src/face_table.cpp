// The face-marker table (docs/pose-import.md, "Face"): MediaPipe canonical face-mesh indices for each
// of the pack's 43 face markers (dbtool/synth face rig names). "L" is the signer's left, which is
// the mesh's "left" too (MediaPipe names face points from the subject's point of view: 263 is the
// left eye's outer corner, 33 the right's). `fallback` uses only points of the 128-point reduced
// set pose-format's reduce_holistic keeps (face contour, eyes, brows, lips; no nose, no mid-cheek).
#include "signcom/posesolve/solver.h"

#include <array>

namespace signcom::posesolve {
namespace {

template <std::size_t N>
using Ix = std::array<std::uint16_t, N>;

// Primary sets (468/478-point mesh).
constexpr Ix<1> kUpperNose{168};
constexpr Ix<1> kForeheadC{151};
constexpr Ix<1> kForeheadL{297}, kForeheadR{67};
constexpr Ix<1> kBrowInnerL{336}, kBrowMidL{334}, kBrowOuterL{300};
constexpr Ix<1> kBrowInnerR{107}, kBrowMidR{105}, kBrowOuterR{70};
constexpr Ix<1> kUpperLidL{386}, kLowerLidL{374}, kUpperLidR{159}, kLowerLidR{145};
constexpr Ix<1> kEyeOuterL{263}, kEyeOuterR{33};
constexpr Ix<1> kTempleL{356}, kTempleR{127};
constexpr Ix<1> kCheekUpperL{330}, kCheekUpperR{101};
constexpr Ix<1> kCheekL{425}, kCheekR{205};
constexpr Ix<1> kCheekLowerL{432}, kCheekLowerR{212};
constexpr Ix<1> kNoseTip{1};
constexpr Ix<1> kNostrilL{294}, kNostrilR{64};
constexpr Ix<1> kNasolabialL{426}, kNasolabialR{206};
constexpr Ix<1> kUpperLipC{0}, kUpperLipL{267}, kUpperLipR{37};
constexpr Ix<1> kLowerLipC{17}, kLowerLipL{314}, kLowerLipR{84};
constexpr Ix<1> kLipCornerL{291}, kLipCornerR{61};
constexpr Ix<1> kLipChinFold{18};
constexpr Ix<1> kChin{152}, kChinL{400}, kChinR{176};
constexpr Ix<1> kJawL{397}, kJawR{172};

// Fallbacks for the reduced set.
constexpr Ix<2> kUpperNoseFb{133, 362};  // between the inner eye corners
constexpr Ix<1> kForeheadCFb{10};
constexpr Ix<2> kCheekLFb{291, 323}, kCheekRFb{61, 93};  // halfway from the lip corner to the contour
constexpr Ix<2> kCheekLowerLFb{291, 361}, kCheekLowerRFb{61, 132};
constexpr Ix<2> kLipChinFoldFb{17, 152};
constexpr Ix<0> kNone{};

#define SIGNCOM_FACE_ROW(name, fb) \
  FaceMarkerSource {               \
#name, k##name, fb             \
  }
#define SIGNCOM_FACE_SAME(name) \
  FaceMarkerSource {            \
#name, k##name, k##name     \
  }

const std::array<FaceMarkerSource, 43> kTable{
    SIGNCOM_FACE_ROW(UpperNose, kUpperNoseFb),
    SIGNCOM_FACE_ROW(ForeheadC, kForeheadCFb),
    SIGNCOM_FACE_SAME(ForeheadL),
    SIGNCOM_FACE_SAME(ForeheadR),
    SIGNCOM_FACE_SAME(BrowInnerL),
    SIGNCOM_FACE_SAME(BrowMidL),
    SIGNCOM_FACE_SAME(BrowOuterL),
    SIGNCOM_FACE_SAME(BrowInnerR),
    SIGNCOM_FACE_SAME(BrowMidR),
    SIGNCOM_FACE_SAME(BrowOuterR),
    SIGNCOM_FACE_SAME(UpperLidL),
    SIGNCOM_FACE_SAME(LowerLidL),
    SIGNCOM_FACE_SAME(UpperLidR),
    SIGNCOM_FACE_SAME(LowerLidR),
    SIGNCOM_FACE_SAME(EyeOuterL),
    SIGNCOM_FACE_SAME(EyeOuterR),
    SIGNCOM_FACE_SAME(TempleL),
    SIGNCOM_FACE_SAME(TempleR),
    SIGNCOM_FACE_ROW(CheekUpperL, kNone),
    SIGNCOM_FACE_ROW(CheekUpperR, kNone),
    SIGNCOM_FACE_ROW(CheekL, kCheekLFb),
    SIGNCOM_FACE_ROW(CheekR, kCheekRFb),
    SIGNCOM_FACE_ROW(CheekLowerL, kCheekLowerLFb),
    SIGNCOM_FACE_ROW(CheekLowerR, kCheekLowerRFb),
    SIGNCOM_FACE_ROW(NoseTip, kNone),
    SIGNCOM_FACE_ROW(NostrilL, kNone),
    SIGNCOM_FACE_ROW(NostrilR, kNone),
    SIGNCOM_FACE_ROW(NasolabialL, kNone),
    SIGNCOM_FACE_ROW(NasolabialR, kNone),
    SIGNCOM_FACE_SAME(UpperLipC),
    SIGNCOM_FACE_SAME(UpperLipL),
    SIGNCOM_FACE_SAME(UpperLipR),
    SIGNCOM_FACE_SAME(LowerLipC),
    SIGNCOM_FACE_SAME(LowerLipL),
    SIGNCOM_FACE_SAME(LowerLipR),
    SIGNCOM_FACE_SAME(LipCornerL),
    SIGNCOM_FACE_SAME(LipCornerR),
    SIGNCOM_FACE_ROW(LipChinFold, kLipChinFoldFb),
    SIGNCOM_FACE_SAME(Chin),
    SIGNCOM_FACE_SAME(ChinL),
    SIGNCOM_FACE_SAME(ChinR),
    SIGNCOM_FACE_SAME(JawL),
    SIGNCOM_FACE_SAME(JawR),
};

#undef SIGNCOM_FACE_ROW
#undef SIGNCOM_FACE_SAME

}  // namespace

std::span<const FaceMarkerSource> face_marker_table() {
  return kTable;
}

}  // namespace signcom::posesolve
