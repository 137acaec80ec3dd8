#pragma once
// GLSL ES 3.00 sources of the avatar program.

namespace signcom::render::detail {

// Maximum morph targets active at once on one primitive (ARKit's 52 fit); the uniform arrays hold
// kMaxActiveMorphs / 4 vec4s.
inline constexpr int kMaxActiveMorphs = 64;

extern const char* const kAvatarVertexShader;
extern const char* const kAvatarFragmentShader;

}  // namespace signcom::render::detail
