#pragma once
// Named tolerances for tests, tied to what produces the error (quantisation, text round trips).
// Keep every numeric tolerance of the suite here.

namespace signcom::test {

// BVH text round trip: values printed with 6 decimals.
inline constexpr float kBvhTextDegrees = 1e-4f;
// Quaternion component error after Euler -> quaternion -> Euler in float.
inline constexpr float kQuatFloat = 1e-5f;
// C3D INT storage: one count of POINT:SCALE (the four Eb015 files use scale -0.0833 / 0.0833 mm).
inline constexpr float kC3dIntScaleSlack = 1.0f;  // multiplied by |scale|
// --- c3d ---
// C3D positions and residuals against the Python `c3d` reader: both compute the same float products,
// so the slack is float rounding on values up to about 2 m.
inline constexpr float kC3dOracleMm = 1e-3f;
// --- end c3d ---
// Millisecond times in EAF.
inline constexpr long long kEafMs = 0;

}  // namespace signcom::test

// ---- codec (fragment_codec / fragment_encoder) ----
namespace signcom::test {
// Rotation components are quantised to round(c * s), s = 2^(bits-1) - 1 (error <= 0.5 / s each).
// Rebuilding a dropped component (|c| >= 0.5) and normalising keep the quaternion within
// 3.5 x 0.5 / s of the source, i.e. a rotation angle within about 2 x that: 4 / s radians bounds it.
constexpr float codec_rotation_angle(int bits) {
  return 4.0f / static_cast<float>((1 << (bits - 1)) - 1) + 1e-5f;
}
// Positions are quantised with step = range / (2^bits - 1): error <= step / 2, plus float rounding
// of origin + level * step, relative to the magnitude of the values.
constexpr float codec_position(float range, int bits, float magnitude) {
  return 0.5f * range / static_cast<float>((1 << bits) - 1) * 1.0001f + 4e-7f * magnitude;
}
// Issue floor: compressed size vs raw float32 (12 bytes root position + 16 bytes per joint per
// frame) at the given maximum model-space joint error.
inline constexpr double kCodecMinRatio = 15.0;
inline constexpr float kCodecMaxModelErrorMm = 0.5f;

// --- synth avatar ---
// Face markers are bisected onto the skin's distance field to float precision (cm).
inline constexpr float kFaceSurfaceCm = 1e-3f;
// glTF skin weights are normalised in float; readers accept 1e-3 around 1.
inline constexpr float kSkinWeightSum = 1e-3f;
}  // namespace signcom::test

// --- stream ---
namespace signcom::test {
// The streamer copies decoded floats and interpolates in float: at integer frames it must equal the
// reader's decode up to float rounding of the copy (exact, in practice).
inline constexpr float kStreamFloat = 1e-6f;
// Slerp against glm::slerp and the split of the arc: two float implementations of sin/acos over
// angles of about 0.2 rad.
inline constexpr float kStreamSlerp = 2e-5f;
}  // namespace signcom::test
// --- end stream ---

// --- anim ---
namespace signcom::test {
// Float slerp/FK of a few joints: angles in degrees, positions in cm (values up to ~200 cm).
inline constexpr float kAnimAngleDeg = 1e-3f;
inline constexpr float kAnimPosition = 1e-3f;
// Two-bone IK: the wrist within this of a reachable target.
inline constexpr float kIkReachCm = 1e-3f;
}  // namespace signcom::test
// --- end anim ---

// --- face ---
namespace signcom::test {
// Online GP without deletion vs the batch posterior (both double, Cholesky vs rank-one updates).
inline constexpr double kFaceGpBatchEquality = 1e-7;
// Float evaluation (signcom::face, polynomial exp) vs the double GP, in blendshape-weight units.
inline constexpr float kFaceFloatEval = 2e-4f;
// Exact GP vs scikit-learn (tests/python/face_exact_gp.py).
inline constexpr double kFaceSklearn = 1e-6;
}  // namespace signcom::test
// --- end face ---

// --- render ---
namespace signcom::test {
// Golden images on Mesa llvmpipe: minimum PSNR (dB, RGB) of a render against its reference PNG.
// Identical Mesa builds give infinity; other llvmpipe versions differ by edge pixels (> 40 dB).
inline constexpr double kGoldenPsnrDb = 32.0;
// Joint matrices vs pygltflib + numpy (tests/unit/render/gltf_oracle.py), relative to the scale.
inline constexpr double kJointMatrixRelative = 1e-4;
// Retargeting the bundled signer's own skeleton: quaternion components.
inline constexpr float kRetargetIdentity = 1e-5f;
}  // namespace signcom::test
// --- end render ---

// ---- latency ----
namespace signcom::test {
// A flat grey image through libjpeg at quality 90 and back: the DC coefficient's quantisation step
// is 3 (the luminance table's 16 x 20%), 3/16 of a level on the mean, and the IFAST IDCT rounds;
// 2 levels bound every pixel with room.
inline constexpr int kJpegFlatLuma = 2;
}  // namespace signcom::test
// ---- end latency ----

// --- gaze ---
namespace signcom::test {
// Eye directions are composed in float from a few quaternion products: well under 0.05 degree.
inline constexpr float kGazeDirDeg = 0.05f;
// An eye "holds" a fixation when its local rotation moves less than this between frames (degrees).
inline constexpr float kGazeHoldDeg = 1e-3f;
// The two eyes' rays meet within this distance (cm) of each other and of their target.
inline constexpr float kGazeVergenceCm = 0.05f;
// Onset of a rotation: the first frame it has turned more than this from its start (degrees).
inline constexpr float kGazeOnsetDeg = 0.5f;
}  // namespace signcom::test
// --- end gaze ---

// --- avatar loading: KHR_mesh_quantization and EXT_meshopt_compression filters ---
namespace signcom::test {
// A normalised integer of `bits` bits (signed: max = 2^(bits-1) - 1, unsigned: 2^bits - 1) holds
// round(v * max): error <= 0.5 / max, plus float rounding.
constexpr float quantised(int bits, bool is_signed) {
  return 0.5f / static_cast<float>(is_signed ? (1 << (bits - 1)) - 1 : (1 << bits) - 1) + 1e-6f;
}
// OCTAHEDRAL filter with 8-bit components: the octahedral grid (8 bits) then BYTE storage of the
// renormalised vector, each within about 1/127.
inline constexpr float kMeshoptOct8 = 2.0f / 127.0f;
// QUATERNION filter with 12-bit components, stored as SHORT: 0.5 / 2047 per kept component and
// the rebuilt one within 3 x that.
inline constexpr float kMeshoptQuat12 = 2.0f / 2047.0f;
// EXPONENTIAL filter, 16-bit mantissa and one exponent per vector: half a step of the largest
// component (|v| <= 8 here: 8 / 2^15).
inline constexpr float kMeshoptExp16Max8 = 8.0f / 32768.0f;
}  // namespace signcom::test
// --- end avatar loading ---
