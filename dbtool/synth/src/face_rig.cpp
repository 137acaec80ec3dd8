// The sample signer's parametric face (see face_rig.h). The neutral skin is a smooth union of
// ellipsoids (skull, face, jaw, chin, cheeks, nose, lips, brow ridges, ears). Each blendshape is an
// operation on points, not a fixed offset: rotations about hinges (jaw, lips, eyelids), slides along
// the skin (brows, cheeks, lip corners) re-projected onto the point's own level set, inflation
// (cheek puff) with a saturating gain. Masks are computed on the neutral point; the operations are
// applied one after another, so weights interact (mouthClose counters jawOpen on the lips).

#include "signcom/synth/face_rig.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace signcom::synth {
namespace {

constexpr std::string_view kArkitNames[kArkitBlendshapeCount] = {
    "eyeBlinkLeft",      "eyeLookDownLeft",    "eyeLookInLeft",
    "eyeLookOutLeft",    "eyeLookUpLeft",      "eyeSquintLeft",
    "eyeWideLeft",       "eyeBlinkRight",      "eyeLookDownRight",
    "eyeLookInRight",    "eyeLookOutRight",    "eyeLookUpRight",
    "eyeSquintRight",    "eyeWideRight",       "jawForward",
    "jawLeft",           "jawRight",           "jawOpen",
    "mouthClose",        "mouthFunnel",        "mouthPucker",
    "mouthLeft",         "mouthRight",         "mouthSmileLeft",
    "mouthSmileRight",   "mouthFrownLeft",     "mouthFrownRight",
    "mouthDimpleLeft",   "mouthDimpleRight",   "mouthStretchLeft",
    "mouthStretchRight", "mouthRollLower",     "mouthRollUpper",
    "mouthShrugLower",   "mouthShrugUpper",    "mouthPressLeft",
    "mouthPressRight",   "mouthLowerDownLeft", "mouthLowerDownRight",
    "mouthUpperUpLeft",  "mouthUpperUpRight",  "browDownLeft",
    "browDownRight",     "browInnerUp",        "browOuterUpLeft",
    "browOuterUpRight",  "cheekPuff",          "cheekSquintLeft",
    "cheekSquintRight",  "noseSneerLeft",      "noseSneerRight",
    "tongueOut",
};

// Indices into the ARKit order.
enum Shape : int {
  kEyeBlinkL,
  kEyeLookDownL,
  kEyeLookInL,
  kEyeLookOutL,
  kEyeLookUpL,
  kEyeSquintL,
  kEyeWideL,
  kEyeBlinkR,
  kEyeLookDownR,
  kEyeLookInR,
  kEyeLookOutR,
  kEyeLookUpR,
  kEyeSquintR,
  kEyeWideR,
  kJawForward,
  kJawLeft,
  kJawRight,
  kJawOpen,
  kMouthClose,
  kMouthFunnel,
  kMouthPucker,
  kMouthLeft,
  kMouthRight,
  kMouthSmileL,
  kMouthSmileR,
  kMouthFrownL,
  kMouthFrownR,
  kMouthDimpleL,
  kMouthDimpleR,
  kMouthStretchL,
  kMouthStretchR,
  kMouthRollLower,
  kMouthRollUpper,
  kMouthShrugLower,
  kMouthShrugUpper,
  kMouthPressL,
  kMouthPressR,
  kMouthLowerDownL,
  kMouthLowerDownR,
  kMouthUpperUpL,
  kMouthUpperUpR,
  kBrowDownL,
  kBrowDownR,
  kBrowInnerUp,
  kBrowOuterUpL,
  kBrowOuterUpR,
  kCheekPuff,
  kCheekSquintL,
  kCheekSquintR,
  kNoseSneerL,
  kNoseSneerR,
  kTongueOut,
};

constexpr float kPi = std::numbers::pi_v<float>;
constexpr float deg(float d) {
  return d * kPi / 180.0f;
}

// The neutral layout. Eye centres match make_signer_skeleton() (LeftEye/RightEye under Head).
constexpr glm::vec3 kRayCentre{0.0f, 7.5f, 0.5f};
constexpr glm::vec3 kLeftEye{3.2f, 8.0f, 8.5f};
constexpr glm::vec3 kRightEye{-3.2f, 8.0f, 8.5f};
constexpr float kEyeRadius = 1.2f;
constexpr float kLidRadius = 1.32f;  // eyelids close on this sphere around the eye centre
constexpr glm::vec3 kJawHinge{0.0f, 6.2f, 1.0f};
constexpr float kJawOpenAngle = 0.48f;  // radians at jawOpen = 1
constexpr float kMouthHalfWidth = 2.1f;
constexpr float kLipGap = 0.0105f;  // radians (about 0.09 cm at the lips)

float mouth_elevation_value() {
  const glm::vec3 d = glm::vec3(0.0f, 3.2f, 9.0f) - kRayCentre;
  return std::atan2(d.y, std::hypot(d.x, d.z));
}

struct Ellipsoid {
  glm::vec3 centre;
  glm::vec3 radii;
};

// Approximate signed distance to an ellipsoid (exact on the surface, a good bound near it).
float ellipsoid_distance(const glm::vec3& p, const Ellipsoid& e) {
  const glm::vec3 q = p - e.centre;
  const float k0 = glm::length(q / e.radii);
  const float k1 = glm::length(q / (e.radii * e.radii));
  if (k1 < 1e-6f) return -std::min(e.radii.x, std::min(e.radii.y, e.radii.z));
  return k0 * (k0 - 1.0f) / k1;
}

// Polynomial smooth minimum with blend radius k.
float smooth_min(float a, float b, float k) {
  const float h = std::max(k - std::abs(a - b), 0.0f) / k;
  return std::min(a, b) - h * h * k * 0.25f;
}

constexpr Ellipsoid kCranium{{0.0f, 9.8f, -0.2f}, {8.0f, 9.0f, 9.9f}};
constexpr Ellipsoid kParts[] = {
    {{0.0f, 3.2f, 3.2f}, {6.0f, 4.8f, 5.8f}},      // lower face and jaw
    {{0.0f, 0.7f, 7.0f}, {2.5f, 1.9f, 1.7f}},      // chin
    {{3.7f, 5.2f, 6.0f}, {2.6f, 2.4f, 2.6f}},      // left cheek
    {{-3.7f, 5.2f, 6.0f}, {2.6f, 2.4f, 2.6f}},     // right cheek
    {{0.0f, 6.2f, 9.4f}, {1.15f, 1.3f, 1.4f}},     // nose tip
    {{0.0f, 8.3f, 9.0f}, {0.75f, 1.7f, 0.8f}},     // nose bridge
    {{0.95f, 5.6f, 8.9f}, {0.6f, 0.5f, 0.6f}},     // left nostril wing
    {{-0.95f, 5.6f, 8.9f}, {0.6f, 0.5f, 0.6f}},    // right nostril wing
    {{0.0f, 3.75f, 8.55f}, {2.1f, 0.65f, 0.75f}},  // upper lip
    {{0.0f, 2.6f, 8.4f}, {1.9f, 0.6f, 0.75f}},     // lower lip
    {{3.1f, 10.2f, 8.2f}, {2.3f, 0.6f, 0.9f}},     // left brow ridge
    {{-3.1f, 10.2f, 8.2f}, {2.3f, 0.6f, 0.9f}},    // right brow ridge
    {{7.9f, 7.8f, -0.5f}, {0.9f, 2.4f, 1.6f}},     // left ear
    {{-7.9f, 7.8f, -0.5f}, {0.9f, 2.4f, 1.6f}},    // right ear
};

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// A smooth bump with compact support: 1 at `c`, 0 outside the ellipsoid of radii `r`.
float bump(const glm::vec3& p, const glm::vec3& c, const glm::vec3& r) {
  const glm::vec3 q = (p - c) / r;
  const float d2 = glm::dot(q, q);
  if (d2 >= 1.0f) return 0.0f;
  const float u = 1.0f - d2;
  return u * u * u;
}

glm::vec3 gradient(const glm::vec3& p) {
  constexpr float h = 0.01f;
  const glm::vec3 g{
      face_surface_distance(p + glm::vec3(h, 0, 0)) - face_surface_distance(p - glm::vec3(h, 0, 0)),
      face_surface_distance(p + glm::vec3(0, h, 0)) - face_surface_distance(p - glm::vec3(0, h, 0)),
      face_surface_distance(p + glm::vec3(0, 0, h)) - face_surface_distance(p - glm::vec3(0, 0, h))};
  const float n = glm::length(g);
  return n > 1e-8f ? g / n : glm::vec3(0.0f, 0.0f, 1.0f);
}

// Moves `q` by the tangential part of `v` in small steps, keeping it on its own level set of the
// skin distance: the point travels over the curved surface (skin sliding), not along a chord.
glm::vec3 slide(glm::vec3 q, const glm::vec3& v) {
  if (glm::dot(v, v) < 1e-12f) return q;
  const float level = face_surface_distance(q);
  constexpr int kSteps = 6;
  const float total = glm::length(v);
  glm::vec3 dir = v / total;
  for (int i = 0; i < kSteps; ++i) {
    const glm::vec3 n = gradient(q);
    glm::vec3 t = dir - n * glm::dot(n, dir);
    const float tl = glm::length(t);
    if (tl < 1e-6f) break;
    t /= tl;
    q += t * (total / kSteps);
    for (int k = 0; k < 2; ++k) q -= gradient(q) * (face_surface_distance(q) - level);
    dir = t;
  }
  return q;
}

// Rotates `q` about the axis through `o` along unit `axis` by `angle` (right-handed).
glm::vec3 rotate_about(const glm::vec3& q, const glm::vec3& o, const glm::vec3& axis, float angle) {
  if (angle == 0.0f) return q;
  const glm::vec3 d = q - o;
  const float c = std::cos(angle);
  const float s = std::sin(angle);
  return o + d * c + glm::cross(axis, d) * s + axis * glm::dot(axis, d) * (1.0f - c);
}

constexpr glm::vec3 kX{1.0f, 0.0f, 0.0f};
constexpr glm::vec3 kY{0.0f, 1.0f, 0.0f};

// Elevation of `p` seen from the ray centre, minus the mouth line's: < 0 below the mouth line.
float mouth_side(const glm::vec3& p) {
  const glm::vec3 d = p - kRayCentre;
  return std::atan2(d.y, std::hypot(d.x, d.z)) - face_layout().mouth_elevation;
}

// 1 on the lower lip and jaw, 0 on the upper lip and above; sharp at the lips, wide at the cheeks.
float lowerness(const glm::vec3& p) {
  const float width = kLipGap * 0.8f + 0.3f * smoothstep(kMouthHalfWidth - 0.2f, 4.5f, std::abs(p.x));
  return smoothstep(width, -width, mouth_side(p));
}

struct Weights {
  std::span<const float> w;
  float operator[](int i) const {
    if (i < 0 || static_cast<std::size_t>(i) >= w.size()) return 0.0f;
    const float v = w[static_cast<std::size_t>(i)];
    return std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
  }
};

// Eyelids of one eye (side +1 left, -1 right): the lids rotate about the eye's horizontal axis and
// lie on the lid sphere while they cover the eye.
glm::vec3 eyelids(glm::vec3 q, const glm::vec3& p, float side, float blink, float squint, float wide,
                  float look_up, float look_down, float look_in, float look_out) {
  const glm::vec3 eye = side > 0.0f ? kLeftEye : kRightEye;
  const glm::vec3 d = p - eye;
  const float r = glm::length(d);
  if (r > 3.0f || d.z < -0.5f) return q;
  const float e = std::atan2(d.y, d.z);
  const float around = (1.0f - smoothstep(1.3f, 2.5f, std::abs(d.x))) * (1.0f - smoothstep(1.6f, 2.7f, r)) *
                       smoothstep(-0.5f, 0.3f, d.z);
  const float up = smoothstep(-0.15f, 0.35f, e) * (1.0f - smoothstep(1.05f, 1.5f, e)) * around;
  const float lo = smoothstep(0.15f, -0.35f, e) * (1.0f - smoothstep(1.05f, 1.5f, -e)) * around;
  // Positive angles lower a point (rotation about +X).
  const float angle =
      up * (1.3f * blink + 0.25f * squint - 0.3f * wide - 0.2f * look_up + 0.3f * look_down) +
      lo * (-0.4f * blink - 0.35f * squint + 0.12f * wide + 0.12f * look_down - 0.06f * look_up);
  const float yaw = (up + lo) * 0.14f * (look_out - look_in) * side;
  if (angle == 0.0f && yaw == 0.0f) return q;
  glm::vec3 dq = q - eye;
  const float rq = glm::length(dq);
  if (rq > 1e-6f) {
    const float cover = std::min(1.0f, std::abs(angle) / 0.3f);
    const float push =
        std::max(0.0f, kLidRadius - rq) * smoothstep(kEyeRadius - 0.3f, kEyeRadius, rq) * cover;
    dq *= (rq + push) / rq;
  }
  dq = rotate_about(dq, glm::vec3(0.0f), kX, angle);
  dq = rotate_about(dq, glm::vec3(0.0f), kY, yaw);
  return eye + dq;
}

// Lip corner of one side on the neutral face (cm).
glm::vec3 lip_corner(float side) {
  return {side * kMouthHalfWidth, 3.3f, 8.1f};
}

glm::vec3 deform(const glm::vec3& p, const Weights& w) {
  glm::vec3 q = p;
  q = eyelids(q, p, 1.0f, w[kEyeBlinkL], w[kEyeSquintL], w[kEyeWideL], w[kEyeLookUpL], w[kEyeLookDownL],
              w[kEyeLookInL], w[kEyeLookOutL]);
  q = eyelids(q, p, -1.0f, w[kEyeBlinkR], w[kEyeSquintR], w[kEyeWideR], w[kEyeLookUpR], w[kEyeLookDownR],
              w[kEyeLookInR], w[kEyeLookOutR]);

  const float low = lowerness(p);
  const float upp = 1.0f - low;

  // Skin slides: brows over the forehead, cheeks and lip corners over the cheek.
  glm::vec3 v{0.0f};
  const float inner_up = w[kBrowInnerUp];
  for (int s = 0; s < 2; ++s) {
    const float side = s == 0 ? 1.0f : -1.0f;
    const float brow = bump(p, {side * 3.0f, 10.3f, 8.3f}, {3.0f, 1.7f, 2.6f});
    const float inner = bump(p, {side * 1.3f, 10.1f, 8.8f}, {1.9f, 1.6f, 2.2f});
    const float outer = bump(p, {side * 4.6f, 10.3f, 8.2f}, {2.1f, 1.6f, 2.6f});
    const float corner = bump(p, lip_corner(side), {1.9f, 1.8f, 2.3f});
    const float cheek = bump(p, {side * 3.5f, 6.0f, 7.6f}, {2.3f, 1.8f, 2.3f});
    const float nose = bump(p, {side * 1.1f, 5.9f, 9.3f}, {1.3f, 1.5f, 1.6f});
    const float wide = s == 0 ? w[kEyeWideL] : w[kEyeWideR];
    v += brow * (w[s == 0 ? kBrowDownL : kBrowDownR] * glm::vec3(-side * 0.3f, -0.75f, 0.0f) +
                 wide * glm::vec3(0.0f, 0.25f, 0.0f));
    v += inner * inner_up * glm::vec3(0.0f, 1.0f, 0.0f);
    v += outer * w[s == 0 ? kBrowOuterUpL : kBrowOuterUpR] * glm::vec3(side * 0.2f, 0.9f, 0.0f);
    v += corner * (w[s == 0 ? kMouthSmileL : kMouthSmileR] * glm::vec3(side * 0.6f, 0.85f, -0.25f) +
                   w[s == 0 ? kMouthFrownL : kMouthFrownR] * glm::vec3(side * 0.12f, -0.8f, 0.0f) +
                   w[s == 0 ? kMouthDimpleL : kMouthDimpleR] * glm::vec3(side * 0.45f, 0.05f, -0.3f) +
                   w[s == 0 ? kMouthStretchL : kMouthStretchR] * glm::vec3(side * 0.75f, -0.4f, 0.0f));
    v += cheek * (w[s == 0 ? kMouthSmileL : kMouthSmileR] * glm::vec3(side * 0.15f, 0.35f, 0.0f) +
                  w[s == 0 ? kCheekSquintL : kCheekSquintR] * glm::vec3(side * 0.1f, 0.55f, 0.0f));
    v += nose * w[s == 0 ? kNoseSneerL : kNoseSneerR] * glm::vec3(0.0f, 0.45f, 0.0f);
  }
  const float mouth = bump(p, {0.0f, 3.2f, 8.3f}, {3.3f, 2.3f, 2.6f});
  v += mouth * (w[kMouthLeft] - w[kMouthRight]) * glm::vec3(0.9f, 0.0f, 0.0f);
  q = slide(q, v);

  // Cheek bulge under a smile and cheek puff: outward along the skin normal, saturating.
  {
    float bulge = 0.0f;
    for (int s = 0; s < 2; ++s) {
      const float side = s == 0 ? 1.0f : -1.0f;
      const float puff_region = bump(p, {side * 3.7f, 3.4f, 7.6f}, {2.6f, 2.5f, 2.8f});
      const float cheek = bump(p, {side * 3.6f, 5.6f, 7.4f}, {2.3f, 1.8f, 2.3f});
      const float puff = w[kCheekPuff];
      bulge += puff_region * 1.1f * (1.0f - std::exp(-2.5f * puff)) / (1.0f - std::exp(-2.5f));
      bulge += cheek * 0.25f *
               (w[s == 0 ? kMouthSmileL : kMouthSmileR] + w[s == 0 ? kCheekSquintL : kCheekSquintR]);
    }
    if (bulge > 0.0f) q += gradient(q) * bulge;
  }

  // Lips: pucker and funnel gather them toward the centre and push them forward; rolls, shrugs,
  // raises and drops rotate each lip about its root.
  const float lips = bump(p, {0.0f, 3.2f, 8.5f}, {2.9f, 1.7f, 1.9f});
  const float upper_lip = bump(p, {0.0f, 3.75f, 8.6f}, {2.5f, 1.0f, 1.6f}) * upp;
  const float lower_lip = bump(p, {0.0f, 2.6f, 8.5f}, {2.4f, 1.1f, 1.6f}) * low;
  const float mouth_y = 3.2f;
  const float gather = w[kMouthPucker] + 0.5f * w[kMouthFunnel];
  if (lips > 0.0f && gather > 0.0f) {
    const float g = lips * std::min(gather, 1.0f);
    q.x *= 1.0f - 0.45f * g;
    q.y = mouth_y + (q.y - mouth_y) * (1.0f - 0.15f * g);
    q.z += 0.85f * lips * std::sin(std::min(gather, 1.0f) * kPi * 0.5f);
  }
  for (int s = 0; s < 2; ++s) {
    const float side = s == 0 ? 1.0f : -1.0f;
    const float half = smoothstep(-0.6f, 1.0f, side * p.x);
    const float press = w[s == 0 ? kMouthPressL : kMouthPressR] * lips * half;
    if (press > 0.0f) q += press * glm::vec3(0.0f, low > 0.5f ? 0.15f : -0.15f, -0.2f);
  }
  const glm::vec3 upper_root{0.0f, 4.35f, 8.1f};
  const glm::vec3 lower_root{0.0f, 2.05f, 8.0f};
  if (upper_lip > 0.0f) {
    const float raise = 0.45f * (w[kMouthUpperUpL] * smoothstep(-0.6f, 1.0f, p.x) +
                                 w[kMouthUpperUpR] * smoothstep(-0.6f, 1.0f, -p.x));
    const float angle = upper_lip * (0.9f * w[kMouthRollUpper] - 0.45f * w[kMouthFunnel] - raise);
    q = rotate_about(q, upper_root, kX, angle);
    q +=
        upper_lip * (w[kMouthShrugUpper] * glm::vec3(0.0f, 0.3f, 0.2f) + raise * glm::vec3(0.0f, 0.5f, 0.0f));
  }
  if (lower_lip > 0.0f) {
    const float drop = 0.45f * (w[kMouthLowerDownL] * smoothstep(-0.6f, 1.0f, p.x) +
                                w[kMouthLowerDownR] * smoothstep(-0.6f, 1.0f, -p.x));
    const float angle = lower_lip * (-0.9f * w[kMouthRollLower] + 0.45f * w[kMouthFunnel] + drop);
    q = rotate_about(q, lower_root, kX, angle);
    q += lower_lip * drop * glm::vec3(0.0f, -0.45f, 0.1f);
  }
  const float chin = bump(p, {0.0f, 1.6f, 8.0f}, {2.7f, 2.2f, 2.3f}) * low;
  q += chin * w[kMouthShrugLower] * glm::vec3(0.0f, 0.45f, 0.15f);

  // Tongue: the floor of the mouth cavity (points inside the head) comes forward.
  if (w[kTongueOut] > 0.0f && face_surface_distance(p) < -0.3f) {
    const float tongue = bump(p, {0.0f, 3.0f, 7.6f}, {1.6f, 1.6f, 2.2f}) * low;
    const float t = w[kTongueOut];
    q += tongue * glm::vec3(0.0f, -0.6f * t * t, 2.6f * t);
  }

  // Jaw: rotation about the hinge (points travel on arcs), the lips following it except where
  // mouthClose holds them together; then sideways swing and forward slide.
  const float jaw_region = low * smoothstep(-3.5f, 1.0f, p.z) * (1.0f - smoothstep(5.8f, 7.5f, p.y)) *
                           (1.0f - smoothstep(6.5f, 8.5f, std::abs(p.x)));
  if (jaw_region > 0.0f || upper_lip > 0.0f) {
    const float open = w[kJawOpen];
    const float close = std::min(w[kMouthClose], open);
    const float lower_tight = bump(p, {0.0f, 2.6f, 8.5f}, {2.6f, 1.2f, 1.7f}) * low;
    const float upper_tight = bump(p, {0.0f, 3.75f, 8.6f}, {2.6f, 1.1f, 1.7f}) * upp;
    const float angle =
        kJawOpenAngle * (open * jaw_region - 0.6f * close * lower_tight + 0.4f * close * upper_tight);
    q = rotate_about(q, kJawHinge, kX, angle);
    // mouthClose on its own presses the lips into each other (as ARKit's target does).
    q += w[kMouthClose] * 0.12f * glm::vec3(0.0f, lower_tight - upper_tight, 0.0f);
    const float swing = 0.12f * (w[kJawLeft] - w[kJawRight]) * jaw_region;
    q = rotate_about(q, {0.0f, 0.0f, 1.0f}, kY, swing);
    q += jaw_region * w[kJawForward] * glm::vec3(0.0f, 0.05f, 0.7f);
  }
  return q;
}

struct MarkerSpec {
  std::string_view name;
  glm::vec3 toward;  // a point near the site; the site is where the ray from the centre meets the skin
};

constexpr MarkerSpec kMarkerSpecs[] = {
    {"UpperNose", {0.0f, 8.4f, 10.0f}},   {"ForeheadC", {0.0f, 13.5f, 9.0f}},
    {"ForeheadL", {3.0f, 13.0f, 9.0f}},   {"ForeheadR", {-3.0f, 13.0f, 9.0f}},
    {"BrowInnerL", {1.3f, 10.4f, 9.5f}},  {"BrowMidL", {3.0f, 10.8f, 9.5f}},
    {"BrowOuterL", {4.7f, 10.4f, 8.5f}},  {"BrowInnerR", {-1.3f, 10.4f, 9.5f}},
    {"BrowMidR", {-3.0f, 10.8f, 9.5f}},   {"BrowOuterR", {-4.7f, 10.4f, 8.5f}},
    {"UpperLidL", {3.2f, 9.3f, 9.6f}},    {"LowerLidL", {3.2f, 6.8f, 9.6f}},
    {"UpperLidR", {-3.2f, 9.3f, 9.6f}},   {"LowerLidR", {-3.2f, 6.8f, 9.6f}},
    {"EyeOuterL", {5.0f, 8.0f, 8.5f}},    {"EyeOuterR", {-5.0f, 8.0f, 8.5f}},
    {"TempleL", {6.6f, 9.5f, 6.0f}},      {"TempleR", {-6.6f, 9.5f, 6.0f}},
    {"CheekUpperL", {3.8f, 6.3f, 9.0f}},  {"CheekUpperR", {-3.8f, 6.3f, 9.0f}},
    {"CheekL", {4.6f, 4.8f, 8.0f}},       {"CheekR", {-4.6f, 4.8f, 8.0f}},
    {"CheekLowerL", {4.4f, 2.8f, 7.0f}},  {"CheekLowerR", {-4.4f, 2.8f, 7.0f}},
    {"NoseTip", {0.0f, 6.1f, 11.0f}},     {"NostrilL", {1.2f, 5.5f, 9.6f}},
    {"NostrilR", {-1.2f, 5.5f, 9.6f}},    {"NasolabialL", {2.4f, 4.6f, 9.0f}},
    {"NasolabialR", {-2.4f, 4.6f, 9.0f}}, {"UpperLipC", {0.0f, 3.8f, 9.5f}},
    {"UpperLipL", {1.1f, 3.7f, 9.5f}},    {"UpperLipR", {-1.1f, 3.7f, 9.5f}},
    {"LowerLipC", {0.0f, 2.6f, 9.5f}},    {"LowerLipL", {1.0f, 2.7f, 9.5f}},
    {"LowerLipR", {-1.0f, 2.7f, 9.5f}},   {"LipCornerL", {2.25f, 3.3f, 8.6f}},
    {"LipCornerR", {-2.25f, 3.3f, 8.6f}}, {"LipChinFold", {0.0f, 1.7f, 9.2f}},
    {"Chin", {0.0f, 0.4f, 9.0f}},         {"ChinL", {1.8f, 0.8f, 8.5f}},
    {"ChinR", {-1.8f, 0.8f, 8.5f}},       {"JawL", {5.6f, 1.5f, 5.0f}},
    {"JawR", {-5.6f, 1.5f, 5.0f}},
};
static_assert(std::size(kMarkerSpecs) == 43);

}  // namespace

std::span<const std::string_view> arkit_blendshape_names() {
  return kArkitNames;
}

const FaceLayout& face_layout() {
  static const FaceLayout layout{
      kRayCentre, mouth_elevation_value(), kLipGap, kMouthHalfWidth, kLeftEye, kRightEye, kEyeRadius,
      kJawHinge};
  return layout;
}

float face_surface_distance(const glm::vec3& p) {
  float d = ellipsoid_distance(p, kCranium);
  for (const Ellipsoid& e : kParts) d = smooth_min(d, ellipsoid_distance(p, e), 0.8f);
  return d;
}

glm::vec3 face_surface_point(const glm::vec3& toward) {
  glm::vec3 dir = toward - kRayCentre;
  const float len = glm::length(dir);
  dir = len > 1e-6f ? dir / len : glm::vec3(0.0f, 0.0f, 1.0f);
  // March inward from outside the head to the first point inside, then bisect.
  float outside = 20.0f;
  float inside = 0.0f;
  for (float r = 20.0f; r > 0.0f; r -= 0.1f) {
    if (face_surface_distance(kRayCentre + dir * r) < 0.0f) {
      inside = r;
      break;
    }
    outside = r;
  }
  for (int i = 0; i < 40; ++i) {
    const float mid = 0.5f * (inside + outside);
    if (face_surface_distance(kRayCentre + dir * mid) < 0.0f) {
      inside = mid;
    } else {
      outside = mid;
    }
  }
  return kRayCentre + dir * (0.5f * (inside + outside));
}

std::span<const FaceMarkerSite> face_marker_sites() {
  static const auto sites = [] {
    std::array<FaceMarkerSite, std::size(kMarkerSpecs)> out{};
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = {kMarkerSpecs[i].name, face_surface_point(kMarkerSpecs[i].toward)};
    }
    return out;
  }();
  return sites;
}

glm::vec3 deform_face_point(const glm::vec3& p, std::span<const float> weights) {
  bool any = false;
  for (float v : weights) any = any || (std::isfinite(v) && v > 0.0f);
  if (!any) return p;
  return deform(p, Weights{weights});
}

}  // namespace signcom::synth
