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
// Millisecond times in EAF.
inline constexpr long long kEafMs = 0;

}  // namespace signcom::test
