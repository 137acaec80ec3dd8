// Motion synthesis of the signing takes: a timeline of sign instances per hand (stroke, hold,
// transitions with coarticulation), sampled at 100 Hz into hand targets that two-bone IK, wrist
// orientation and handshape flexion turn into joint rotations; breathing, sway, head non-manuals,
// eye gaze and capture-like jitter on top. Blendshape weights come from the same timeline.

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

#include "corpus_take.h"
#include "signcom/synth/face_rig.h"
#include "signcom/synth/skeleton.h"

namespace signcom::synth {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr float kDeg = kPi / 180.0f;

float min_jerk(float u) {
  u = std::clamp(u, 0.0f, 1.0f);
  return u * u * u * (10.0f + u * (-15.0f + 6.0f * u));
}

glm::quat axis_angle(glm::vec3 axis, float radians) {
  return glm::angleAxis(radians, glm::normalize(axis));
}
glm::quat rx(float r) {
  return axis_angle({1, 0, 0}, r);
}
glm::quat ry(float r) {
  return axis_angle({0, 1, 0}, r);
}
glm::quat rz(float r) {
  return axis_angle({0, 0, 1}, r);
}

// Mirrors a rotation across the body's mid-plane (x -> -x).
glm::quat mirror(const glm::quat& q) {
  return glm::quat(q.w, q.x, -q.y, -q.z);
}
glm::vec3 mirror(const glm::vec3& v) {
  return {-v.x, v.y, v.z};
}

// `v` made perpendicular to unit `d`; `fallback` when `v` is (nearly) parallel.
glm::vec3 perpendicular(glm::vec3 v, glm::vec3 d, glm::vec3 fallback) {
  glm::vec3 p = v - glm::dot(v, d) * d;
  if (glm::length(p) < 1e-4f) p = fallback - glm::dot(fallback, d) * d;
  if (glm::length(p) < 1e-4f) p = glm::vec3(d.y, d.z, d.x) - glm::dot(glm::vec3(d.y, d.z, d.x), d) * d;
  return glm::normalize(p);
}

// The rotation taking the bind frame (bind_dir, bind_ref) onto (dir, ref); refs are made
// perpendicular to their directions.
glm::quat frame_rotation(glm::vec3 bind_dir, glm::vec3 bind_ref, glm::vec3 dir, glm::vec3 ref) {
  bind_dir = glm::normalize(bind_dir);
  bind_ref = perpendicular(bind_ref, bind_dir, {0, 1, 0});
  dir = glm::normalize(dir);
  ref = perpendicular(ref, dir, bind_ref);
  const glm::mat3 b(bind_dir, bind_ref, glm::cross(bind_dir, bind_ref));
  const glm::mat3 d(dir, ref, glm::cross(dir, ref));
  return glm::normalize(glm::quat_cast(d * glm::transpose(b)));
}

Handshape lerp_shape(const Handshape& a, const Handshape& b, float u) {
  Handshape h;
  for (std::size_t i = 0; i < 5; ++i) {
    h.base[i] = a.base[i] + (b.base[i] - a.base[i]) * u;
    h.curl[i] = a.curl[i] + (b.curl[i] - a.curl[i]) * u;
  }
  h.spread = a.spread + (b.spread - a.spread) * u;
  h.thumb = a.thumb + (b.thumb - a.thumb) * u;
  return h;
}

// A hand's target at one instant, in the right hand's frame (mirrored for the left hand).
struct HandPose {
  glm::vec3 pos{0.0f};
  glm::vec3 palm{0.0f, 0.0f, -1.0f};
  glm::vec3 fingers{0.0f, -1.0f, 0.0f};
  Handshape shape;
};

HandPose blend(const HandPose& a, const HandPose& b, float u) {
  HandPose p;
  p.pos = a.pos + (b.pos - a.pos) * u;
  p.palm = glm::normalize(a.palm + (b.palm - a.palm) * u + glm::vec3(0.0f, 0.0f, -1e-3f));
  p.fingers = glm::normalize(a.fingers + (b.fingers - a.fingers) * u + glm::vec3(0.0f, -1e-3f, 0.0f));
  p.shape = lerp_shape(a.shape, b.shape, u);
  return p;
}

// One stretch of a hand's timeline: a sign's stroke and hold, or rest (sign == nullptr).
struct HandSegment {
  double t0 = 0.0, stroke_end = 0.0, t1 = 0.0;
  const SignDescription* sign = nullptr;
  bool weak = false;  // the weak hand's hold in a dominant_weak sign
  bool left = false;  // the pose is mirrored
  bool reverse = false;
  float amp = 1.0f;
  float phase = 0.0f;       // cycles, for alternating movements
  glm::vec3 offset{0.0f};   // per-instance placement variation (cm)
  glm::vec3 coartic{0.0f};  // start displacement toward the previous sign, fading out in the stroke
};

class Synth {
 public:
  Synth(const SignLexicon& lex, CorpusRng& rng) : lex_(lex), rng_(rng) {
    rest_.pos = {-20.0f, 92.0f, 14.0f};
    if (auto it = lex.locations.find("rest"); it != lex.locations.end()) rest_.pos = it->second;
    rest_.palm = glm::normalize(glm::vec3(0.3f, 0.0f, -1.0f));
    rest_.fingers = glm::normalize(glm::vec3(0.0f, -1.0f, 0.4f));
    if (auto it = lex.handshapes.find("relaxed"); it != lex.handshapes.end()) rest_.shape = it->second;
  }

  HandPose sign_pose(const HandSegment& s, double t) const {
    if (s.sign == nullptr) {
      HandPose p = rest_;
      p.pos += glm::vec3(0.6f * std::sin(0.9f * static_cast<float>(t)),
                         0.4f * std::sin(1.3f * static_cast<float>(t)), 0.0f);
      return p;
    }
    const SignDescription& d = *s.sign;
    const double stroke = std::max(1e-3, s.stroke_end - s.t0);
    float u = static_cast<float>(std::clamp((t - s.t0) / stroke, 0.0, 1.0));
    if (s.reverse) u = 1.0f - u;
    HandPose p;
    if (s.weak) {
      p.pos = d.weak_location + s.offset;
      p.palm = d.weak_palm;
      p.fingers = d.weak_fingers;
      p.shape = lex_.handshapes.at(d.weak_handshape);
      return p;
    }
    const float e = min_jerk(u);
    const float size = d.size * s.amp;
    const int n = d.repeat;
    const float cyc = 2.0f * kPi * (static_cast<float>(n) * u + s.phase);
    const glm::vec3 a = d.start + s.offset;
    const glm::vec3 b = d.end + s.offset;
    glm::vec3 pos = a;
    glm::vec3 palm = d.palm, fingers = d.fingers;
    Handshape shape =
        lerp_shape(lex_.handshapes.at(d.handshape_start), lex_.handshapes.at(d.handshape_end), e);
    switch (d.movement) {
      case SignMovement::hold:
        pos = a + glm::vec3(0.0f, 0.3f * std::sin(kPi * u), 0.0f);
        break;
      case SignMovement::point:
        pos = a + d.direction * (size * std::sin(kPi * e));
        break;
      case SignMovement::straight:
        pos = d.has_end_location ? a + (b - a) * (e * (0.8f + 0.2f * s.amp)) : a + d.direction * (size * e);
        break;
      case SignMovement::arc: {
        const glm::vec3 chord = d.has_end_location ? (b - a) * (0.8f + 0.2f * s.amp) : d.direction * size;
        const glm::vec3 up =
            perpendicular({0.0f, 1.0f, 0.0f},
                          glm::length(chord) > 1e-3f ? glm::normalize(chord) : glm::vec3(0, 0, 1), {0, 0, 1});
        pos = a + chord * e + up * (0.3f * glm::length(chord) * std::sin(kPi * e));
        break;
      }
      case SignMovement::circle: {
        glm::vec3 ax{1, 0, 0}, bx{0, 1, 0};
        if (d.plane == "horizontal") bx = {0, 0, 1};
        if (d.plane == "side") ax = {0, 0, 1};
        const float r = 0.5f * size;
        const float ang = 2.0f * kPi * (static_cast<float>(n) * e + s.phase);
        pos = a + (b - a) * e + ax * (r * (std::cos(ang) - 1.0f)) + bx * (r * std::sin(ang));
        break;
      }
      case SignMovement::repeated:
        pos = a + (b - a) * e + d.direction * (size * 0.5f * (1.0f - std::cos(cyc)));
        break;
      case SignMovement::zigzag: {
        const float k = std::min(2.999f, 3.0f * e);
        const int leg = static_cast<int>(k);
        const float w = k - static_cast<float>(leg);
        const glm::vec2 pts[4] = {{0, 0}, {1, 0}, {0, -1}, {1, -1}};
        const glm::vec2 q = pts[leg] + (pts[leg + 1] - pts[leg]) * w;
        pos = a + glm::vec3(q.x * size, q.y * size, 0.0f);
        break;
      }
      case SignMovement::wiggle:
        pos = a + (b - a) * e;
        for (std::size_t f = 1; f < 5; ++f)
          shape.curl[f] =
              std::clamp(shape.curl[f] + 0.25f * std::sin(cyc + 1.3f * static_cast<float>(f)), 0.0f, 1.0f);
        break;
      case SignMovement::twist: {
        pos = a + (b - a) * e;
        const glm::quat q = axis_angle(fingers, 35.0f * kDeg * s.amp * std::sin(cyc));
        palm = q * palm;
        break;
      }
    }
    pos += s.coartic * (1.0f - min_jerk(std::min(1.0f, u / 0.35f)));
    p.pos = pos;
    p.palm = palm;
    p.fingers = fingers;
    p.shape = shape;
    return p;
  }

  HandPose pose(const HandSegment& s, double t) const {
    HandPose p = sign_pose(s, t);
    if (s.left) {
      p.pos = mirror(p.pos);
      p.palm = mirror(p.palm);
      p.fingers = mirror(p.fingers);
    }
    return p;
  }

  // The pose of a hand's timeline at time t; `cursor` is advanced monotonically.
  HandPose sample(const std::vector<HandSegment>& segs, std::size_t& cursor, double t, bool left) const {
    while (cursor + 1 < segs.size() && segs[cursor + 1].t0 <= t) ++cursor;
    const HandSegment& s = segs[cursor];
    if (t <= s.t1 || cursor + 1 >= segs.size()) return pose(s, std::min(t, s.t1 + 10.0));
    const HandSegment& n = segs[cursor + 1];
    const float u = min_jerk(static_cast<float>((t - s.t1) / std::max(1e-3, n.t0 - s.t1)));
    (void)left;
    return blend(pose(s, s.t1), pose(n, n.t0), u);
  }

  const HandPose& rest() const { return rest_; }

 private:
  const SignLexicon& lex_;
  CorpusRng& rng_;
  HandPose rest_;
};

struct Span {
  double t0 = 0.0, t1 = 0.0;
  std::string kind;  // expression name, head movement or gaze target
  float gain = 1.0f;
};

// Attack/release envelope of a span at time t.
float envelope(const Span& s, double t, double ramp) {
  if (t < s.t0 - ramp || t > s.t1 + ramp) return 0.0f;
  const double up = std::clamp((t - (s.t0 - ramp)) / ramp, 0.0, 1.0);
  const double down = std::clamp(((s.t1 + ramp) - t) / ramp, 0.0, 1.0);
  return min_jerk(static_cast<float>(std::min(up, down)));
}

std::string phonetic_of(const SignDescription& d, bool reverse) {
  static constexpr const char* kHands[] = {"one", "symmetric", "alternating", "dominant_weak"};
  static constexpr const char* kMov[] = {"hold",     "point",  "straight", "arc",  "circle",
                                         "repeated", "zigzag", "wiggle",   "twist"};
  std::string s = "hs=" + d.handshape_start;
  if (d.handshape_end != d.handshape_start) s += ">" + d.handshape_end;
  s += " loc=" + d.location_start;
  if (d.location_end != d.location_start) s += ">" + d.location_end;
  s += std::string(" mov=") + kMov[static_cast<int>(d.movement)];
  s += " palm=" + d.palm_name + " fingers=" + d.fingers_name;
  s += std::string(" hands=") + kHands[static_cast<int>(d.hands)];
  if (d.hands == SignHands::dominant_weak) s += " weak=" + d.weak_handshape + "@" + d.weak_location_name;
  if (reverse) s += " reversed";
  return s;
}

std::int64_t to_ms(double t) {
  return static_cast<std::int64_t>(std::llround(t * 100.0)) * 10;
}

// Local rotations of one hand's fingers for a handshape, in the left hand's convention (the right
// hand mirrors them). `rot` is indexed by joint; `first` is the hand's first finger joint index.
struct FingerJoints {
  int thumb[3];
  int meta[4];
  int phal[4][3];
};

void finger_rotations(const Handshape& h, const FingerJoints& fj, bool left, std::span<glm::quat> rot) {
  auto put = [&](int j, const glm::quat& q) { rot[static_cast<std::size_t>(j)] = left ? q : mirror(q); };
  static constexpr float kSpread[4] = {-12.0f, 0.0f, 8.0f, 16.0f};
  for (int k = 0; k < 4; ++k) {
    const std::size_t f = static_cast<std::size_t>(k + 1);
    const float cup = (k >= 2 ? 0.12f * h.base[f] : 0.0f);
    put(fj.meta[k], rz(-cup * 30.0f * kDeg));
    put(fj.phal[k][0], ry(kSpread[k] * h.spread * kDeg) * rz(-h.base[f] * 85.0f * kDeg));
    put(fj.phal[k][1], rz(-h.curl[f] * 100.0f * kDeg));
    put(fj.phal[k][2], rz(-h.curl[f] * 70.0f * kDeg));
  }
  const glm::vec3 tdir = glm::normalize(glm::vec3(0.8f, -0.2f, 0.5657f));
  const glm::vec3 flex_axis = glm::normalize(glm::cross(tdir, glm::normalize(glm::vec3(0.0f, -1.0f, -0.5f))));
  put(fj.thumb[0], ry(35.0f * h.thumb * kDeg) * rx(45.0f * h.thumb * kDeg));
  put(fj.thumb[1], axis_angle(flex_axis, h.base[0] * 60.0f * kDeg));
  put(fj.thumb[2], axis_angle(flex_axis, h.curl[0] * 80.0f * kDeg));
}

FingerJoints finger_joints(const Skeleton& sk, const std::string& side) {
  FingerJoints fj{};
  for (int i = 0; i < 3; ++i) fj.thumb[i] = sk.find(side + "HandThumb" + std::to_string(i + 1));
  static const char* kNames[4] = {"Index", "Middle", "Ring", "Pinky"};
  for (int k = 0; k < 4; ++k) {
    fj.meta[k] = sk.find(side + "Hand" + kNames[k] + "0");
    for (int i = 0; i < 3; ++i) fj.phal[k][i] = sk.find(side + "Hand" + kNames[k] + std::to_string(i + 1));
  }
  return fj;
}

// Joint indices the synthesis drives.
struct BodyJoints {
  int hips, spine, spine1, spine2, neck, head, leye, reye;
  int shoulder[2], arm[2], forearm[2], hand[2];  // [0] left, [1] right
  FingerJoints fingers[2];
};

BodyJoints body_joints(const Skeleton& sk) {
  BodyJoints b{};
  b.hips = sk.find("Hips");
  b.spine = sk.find("Spine");
  b.spine1 = sk.find("Spine1");
  b.spine2 = sk.find("Spine2");
  b.neck = sk.find("Neck");
  b.head = sk.find("Head");
  b.leye = sk.find("LeftEye");
  b.reye = sk.find("RightEye");
  const std::string sides[2] = {"Left", "Right"};
  for (int s = 0; s < 2; ++s) {
    b.shoulder[s] = sk.find(sides[s] + "Shoulder");
    b.arm[s] = sk.find(sides[s] + "Arm");
    b.forearm[s] = sk.find(sides[s] + "ForeArm");
    b.hand[s] = sk.find(sides[s] + "Hand");
    b.fingers[s] = finger_joints(sk, sides[s]);
  }
  return b;
}

// Arm rotations for one side from a hand target in the chest frame (already expressed there).
void solve_arm(const Skeleton& sk, const BodyJoints& bj, int side, const HandPose& target_c,
               std::span<glm::quat> rot) {
  const float sx = side == 0 ? 1.0f : -1.0f;
  const glm::vec3 xb(sx, 0.0f, 0.0f);
  const std::size_t js = static_cast<std::size_t>(bj.shoulder[side]);
  const std::size_t ja = static_cast<std::size_t>(bj.arm[side]);
  const std::size_t jf = static_cast<std::size_t>(bj.forearm[side]);
  const std::size_t jh = static_cast<std::size_t>(bj.hand[side]);
  const glm::vec3 clav_off = sk.offsets[js];
  const float l1 = glm::length(sk.offsets[jf]);
  const float l2 = glm::length(sk.offsets[jh]);

  // Clavicle: elevation when the hand is high, protraction when it reaches forward.
  const float elev = std::clamp((target_c.pos.y - clav_off.y) / 30.0f, -0.2f, 1.0f) * 12.0f * kDeg;
  const float prot = std::clamp((target_c.pos.z - 20.0f) / 30.0f, 0.0f, 1.0f) * 10.0f * kDeg;
  const glm::quat q_clav = ry(-sx * prot) * rz(sx * elev);
  rot[js] = q_clav;
  const glm::vec3 s = clav_off + q_clav * sk.offsets[ja];

  glm::vec3 to = target_c.pos - s;
  float d = glm::length(to);
  const glm::vec3 n = d > 1e-4f ? to / d : glm::vec3(sx, 0.0f, 0.0f);
  d = std::clamp(d, std::fabs(l1 - l2) + 2.0f, l1 + l2 - 0.3f);
  const glm::vec3 w = s + n * d;
  const glm::vec3 pole = glm::normalize(glm::vec3(sx * 0.45f, -1.0f, -0.3f));
  const glm::vec3 m = perpendicular(pole, n, {0.0f, -1.0f, 0.0f});
  const float a = (l1 * l1 - l2 * l2 + d * d) / (2.0f * d);
  const float h = std::sqrt(std::max(0.0f, l1 * l1 - a * a));
  const glm::vec3 e = s + n * a + m * h;

  const glm::vec3 up_dir = glm::normalize(e - s);
  const glm::vec3 fore_dir = glm::normalize(w - e);
  const glm::quat q_up = frame_rotation(xb, {0.0f, 0.0f, 1.0f}, up_dir, perpendicular(w - e, up_dir, -m));
  // Limit the wrist's bend: the fingers point at most 70 degrees away from the forearm.
  glm::vec3 fingers = glm::normalize(target_c.fingers);
  const float cosang = std::clamp(glm::dot(fingers, fore_dir), -1.0f, 1.0f);
  const float ang = std::acos(cosang);
  const float max_ang = 70.0f * kDeg;
  if (ang > max_ang) {
    const glm::vec3 perp = perpendicular(fingers, fore_dir, target_c.palm);
    fingers = std::cos(max_ang) * fore_dir + std::sin(max_ang) * perp;
  }
  const glm::vec3 palm = perpendicular(target_c.palm, fingers, {0.0f, -1.0f, 0.0f});
  const glm::quat q_hand = frame_rotation(xb, {0.0f, -1.0f, 0.0f}, fingers, palm);
  // The forearm's twist follows the palm halfway between the elbow's natural roll and the hand.
  const glm::vec3 natural = q_up * glm::vec3(0.0f, -1.0f, 0.0f);
  const glm::vec3 roll_ref =
      glm::normalize(perpendicular(natural, fore_dir, palm) + perpendicular(palm, fore_dir, natural));
  const glm::quat q_fore = frame_rotation(xb, {0.0f, -1.0f, 0.0f}, fore_dir, roll_ref);
  rot[ja] = glm::inverse(q_clav) * q_up;
  rot[jf] = glm::inverse(q_up) * q_fore;
  rot[jh] = glm::inverse(q_fore) * q_hand;
}

// Per-joint capture-like jitter: a first-order filtered random rotation vector.
struct Jitter {
  std::vector<glm::vec3> state;
  std::vector<float> sigma;
  void step(CorpusRng& rng, std::span<glm::quat> rot) {
    for (std::size_t j = 0; j < state.size(); ++j) {
      state[j] = 0.85f * state[j] + 0.15f * glm::vec3(rng.gauss(), rng.gauss(), rng.gauss()) * sigma[j];
      if (sigma[j] == 0.0f) continue;
      const float a = glm::length(state[j]);
      if (a > 1e-7f) rot[j] = rot[j] * glm::angleAxis(a, state[j] / a);
    }
  }
};

void add_expression(const SignLexicon* lex, const std::string& name, float gain, std::span<float> w) {
  if (lex == nullptr) return;
  auto it = lex->expressions.find(name);
  if (it == lex->expressions.end()) return;
  for (const auto& [idx, weight] : it->second) w[static_cast<std::size_t>(idx)] += weight * gain;
}

// Blinks: 160 ms closures (16 frames) at irregular intervals, the first 0-2 s after `first`, then every
// 2.2-5.2 s, laid over whatever the eyelid weights already hold (the larger value wins).
void add_blinks(std::vector<float>& weights, std::uint32_t frames, double first, std::size_t blink_l,
                std::size_t blink_r, CorpusRng& rng) {
  double tb = first + 2.0 * rng.uniform_d();
  while (tb * kCorpusRate + 16 < frames) {
    const std::uint32_t f0 = static_cast<std::uint32_t>(tb * kCorpusRate);
    for (std::uint32_t k = 0; k < 16; ++k) {
      const float v = std::sin(kPi * static_cast<float>(k) / 16.0f);
      float* w = weights.data() + std::size_t{f0 + k} * kArkitBlendshapeCount;
      w[blink_l] = std::max(w[blink_l], v);
      w[blink_r] = std::max(w[blink_r], v * 0.97f);
    }
    tb += 2.2 + 3.0 * rng.uniform_d();
  }
}

struct GazeState {
  glm::vec2 current{0.0f}, target{0.0f};
  double next_saccade = 0.5;
};

}  // namespace

Result<TakeData> synthesize_take(const SignLexicon& lex, const std::string& name,
                                 const std::vector<StoryUtterance>& utterances, CorpusRng& rng) {
  TakeData take;
  take.name = name;
  Synth synth(lex, rng);
  std::vector<HandSegment> hands[2];  // [0] left, [1] right
  std::vector<Span> face, head, gaze;
  double t = 0.0;
  auto add_rest = [&](double t0, double t1) {
    for (int s = 0; s < 2; ++s) {
      HandSegment r;
      r.t0 = t0;
      r.stroke_end = t1;
      r.t1 = t1;
      r.left = s == 0;
      hands[s].push_back(r);
    }
  };
  add_rest(0.0, 0.6);
  t = 0.6;
  for (const StoryUtterance& u : utterances) {
    bool first = true;
    bool prev_letter = false;
    double clause_start = -1.0;
    int clause = -1;
    glm::vec3 prev_end = synth.rest().pos;
    double utt_t0 = -1.0;
    for (std::size_t i = 0; i < u.tokens.size(); ++i) {
      const StoryToken& tok = u.tokens[i];
      auto it = lex.signs.find(tok.gloss);
      if (it == lex.signs.end())
        return fail(ErrorCode::not_found, name + " \"" + u.text + "\"",
                    "gloss '" + tok.gloss + "' is not in the sign file");
      const SignDescription& d = it->second;
      bool reverse = false, big = false, small = false;
      double speed = 1.0;
      for (const std::string& m : tok.modifiers) {
        if (m == "reverse") reverse = true;
        if (m == "fast") speed = 0.72;
        if (m == "slow") speed = 1.35;
        if (m == "big") big = true;
        if (m == "small") small = true;
      }
      const double trans = first ? 0.35 : (prev_letter && tok.letter ? 0.07 : 0.15);
      t += trans * rng.range_d(0.85, 1.15);
      if (tok.clause != clause) {
        clause = tok.clause;
        clause_start = t;
      }
      const double dur = static_cast<double>(d.duration) * rng.range_d(0.88, 1.12) * speed;
      const double hold = tok.letter ? 0.04 : 0.06 + 0.05 * rng.uniform_d();
      const float amp = rng.range(0.85f, 1.15f) * (big ? 1.45f : 1.0f) * (small ? 0.6f : 1.0f);
      HandSegment rs;
      rs.t0 = t;
      rs.stroke_end = t + dur;
      rs.t1 = t + dur + hold;
      rs.sign = &d;
      rs.reverse = reverse;
      rs.amp = amp;
      rs.offset = glm::vec3(rng.gauss(), rng.gauss(), rng.gauss()) * 0.8f;
      const glm::vec3 start = reverse ? d.end : d.start;
      rs.coartic = (prev_end - start) * 0.12f;
      HandSegment ls = rs;
      ls.left = true;
      ls.offset = mirror(rs.offset) * 0.0f + glm::vec3(rng.gauss(), rng.gauss(), rng.gauss()) * 0.8f;
      bool left_used = true;
      switch (d.hands) {
        case SignHands::one:
          ls.sign = nullptr;
          left_used = false;
          break;
        case SignHands::symmetric:
          break;
        case SignHands::alternating:
          ls.phase = 0.5f / static_cast<float>(std::max(1, d.repeat));
          break;
        case SignHands::dominant_weak:
          ls.weak = true;
          break;
      }
      ls.coartic = glm::vec3(0.0f);
      hands[1].push_back(rs);
      hands[0].push_back(ls);
      prev_end = synth.sign_pose(rs, rs.t1).pos;

      const std::string gloss = tok.gloss;
      if (utt_t0 < 0.0) utt_t0 = rs.t0;
      take.annotations.push_back(
          {"RH-gloss", to_ms(rs.t0), to_ms(rs.t1), gloss, phonetic_of(d, reverse), d.gram_class});
      if (left_used) take.annotations.push_back({"LH-gloss", to_ms(rs.t0), to_ms(rs.t1), gloss, {}, {}});
      std::vector<std::string> exprs = d.face;
      if (reverse) exprs.push_back("negation");
      if (big) exprs.push_back("big");
      if (small) exprs.push_back("small");
      if (!exprs.empty()) {
        std::string label;
        for (const std::string& e : exprs) {
          face.push_back({rs.t0 - 0.04, rs.t1, e, rng.range(0.8f, 1.1f)});
          if (!label.empty()) label += "+";
          label += e;
        }
        take.annotations.push_back({"Face", to_ms(rs.t0 - 0.04), to_ms(rs.t1), label, {}, {}});
      }
      std::string hmov = d.head;
      if (reverse) hmov = "shake";
      if (!hmov.empty()) head.push_back({rs.t0, rs.t1, hmov, rng.range(0.8f, 1.2f)});
      if (!d.gaze.empty()) {
        gaze.push_back({rs.t0 - 0.05, rs.t1, d.gaze, 1.0f});
        take.annotations.push_back({"Gaze", to_ms(rs.t0 - 0.05), to_ms(rs.t1), d.gaze, {}, {}});
      } else if (tok.letter && (i == 0 || !u.tokens[i - 1].letter)) {
        // Fingerspelling: the eyes follow the hand over the whole word.
        std::size_t k = i;
        double word_end = rs.t1;
        double tk = rs.t1;
        while (k + 1 < u.tokens.size() && u.tokens[k + 1].letter) {
          ++k;
          tk += 0.3;
        }
        word_end = tk;
        gaze.push_back({rs.t0, word_end, "hands", 1.0f});
        take.annotations.push_back({"Gaze", to_ms(rs.t0), to_ms(word_end), "hands", {}, {}});
      }
      t = rs.t1;
      const bool clause_end = i + 1 == u.tokens.size() || u.tokens[i + 1].clause != tok.clause;
      if (clause_end && tok.question) {
        face.push_back({clause_start - 0.1, t + 0.1, "question", 1.0f});
        take.annotations.push_back({"Face", to_ms(clause_start - 0.1), to_ms(t + 0.1), "question", {}, {}});
        head.push_back({clause_start, t, "forward", 0.7f});
      }
      if (tok.pause_after) t += 0.15 * rng.range_d(0.8, 1.2);
      first = false;
      prev_letter = tok.letter;
    }
    take.annotations.push_back({"Sentence", to_ms(utt_t0), to_ms(t), u.text, {}, {}});
    t += 0.3;
    add_rest(t, t + 0.35);
    t += 0.35;
  }
  t += 0.3;
  add_rest(t, t + 0.5);
  t += 0.5;
  std::stable_sort(take.annotations.begin(), take.annotations.end(),
                   [](const TakeAnnotation& a, const TakeAnnotation& b) {
                     return a.tier != b.tier ? a.tier < b.tier : a.start_ms < b.start_ms;
                   });
  // Face annotations of one tier must not overlap: merge overlapping ones.
  {
    std::vector<TakeAnnotation> merged;
    for (const TakeAnnotation& a : take.annotations) {
      if (!merged.empty() && merged.back().tier == a.tier && a.start_ms < merged.back().end_ms) {
        merged.back().end_ms = std::max(merged.back().end_ms, a.end_ms);
        if (merged.back().value.find(a.value) == std::string::npos) merged.back().value += "+" + a.value;
        continue;
      }
      merged.push_back(a);
    }
    take.annotations = std::move(merged);
  }

  const std::uint32_t frames = static_cast<std::uint32_t>(std::ceil(t * kCorpusRate));
  Motion& mo = take.motion;
  mo.skeleton = make_signer_skeleton();
  mo.frame_time = 1.0 / kCorpusRate;
  mo.frame_count = frames;
  const std::size_t nj = mo.skeleton.joint_count();
  mo.rotations.assign(std::size_t{frames} * nj, glm::quat(1, 0, 0, 0));
  mo.translations.resize(std::size_t{frames} * nj);
  mo.animated_translation.assign(nj, 0);
  mo.animated_translation[0] = 1;
  take.weights.assign(std::size_t{frames} * kArkitBlendshapeCount, 0.0f);

  const Skeleton& sk = mo.skeleton;
  const BodyJoints bj = body_joints(sk);
  Jitter jitter{std::vector<glm::vec3>(nj, glm::vec3(0.0f)), std::vector<float>(nj, 0.12f * kDeg)};
  for (std::size_t j = 0; j < nj; ++j)
    if (sk.parts[j] == BodyPart::LeftFingers || sk.parts[j] == BodyPart::RightFingers)
      jitter.sigma[j] = 0.3f * kDeg;
  // No jitter where markers would not see it: metacarpals (rigid in the palm) and the legs.
  for (std::size_t j = 1; j < nj; ++j)
    if (sk.names[j].ends_with('0') || sk.parts[j] == BodyPart::LowerBody) jitter.sigma[j] = 0.0f;
  std::size_t cursor[2] = {0, 0};
  GazeState gz;
  double next_blink = 1.0 + 2.0 * rng.uniform_d();
  const float phase_a = rng.range(0.0f, 6.28f), phase_b = rng.range(0.0f, 6.28f);
  const auto names = arkit_blendshape_names();
  auto bs = [&](std::string_view n) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return i;
    return std::size_t{0};
  };
  const std::size_t blink_l = bs("eyeBlinkLeft"), blink_r = bs("eyeBlinkRight"), jaw = bs("jawOpen");
  const struct {
    std::size_t down_l, down_r, up_l, up_r, in_l, in_r, out_l, out_r;
  } look{bs("eyeLookDownLeft"), bs("eyeLookDownRight"), bs("eyeLookUpLeft"),  bs("eyeLookUpRight"),
         bs("eyeLookInLeft"),   bs("eyeLookInRight"),   bs("eyeLookOutLeft"), bs("eyeLookOutRight")};
  float jaw_noise = 0.0f;

  for (std::uint32_t f = 0; f < frames; ++f) {
    const double tt = static_cast<double>(f) / kCorpusRate;
    const float tf = static_cast<float>(tt);
    std::span<glm::quat> rot(mo.rotations.data() + std::size_t{f} * nj, nj);
    std::span<glm::vec3> tr(mo.translations.data() + std::size_t{f} * nj, nj);
    for (std::size_t j = 0; j < nj; ++j) tr[j] = sk.offsets[j];
    const float breath = std::sin(2.0f * kPi * tf / 4.2f + phase_a);
    tr[0] = sk.offsets[0] +
            glm::vec3(0.4f * std::sin(2.0f * kPi * tf / 9.1f + phase_b), 0.25f * breath,
                      0.3f * std::sin(2.0f * kPi * tf / 7.3f)) +
            glm::vec3(rng.gauss(), rng.gauss(), rng.gauss()) * 0.03f;
    rot[static_cast<std::size_t>(bj.hips)] = ry(1.0f * kDeg * std::sin(2.0f * kPi * tf / 11.0f + phase_a));
    float lean = 0.0f, nod = 0.0f, shake = 0.0f, tilt = 0.0f;
    for (const Span& s : head) {
      const float e = envelope(s, tt, 0.12);
      if (e <= 0.0f) continue;
      const float local = static_cast<float>((tt - s.t0) / std::max(1e-3, s.t1 - s.t0));
      if (s.kind == "nod") nod += s.gain * e * 9.0f * kDeg * std::sin(2.0f * kPi * 2.0f * local);
      if (s.kind == "shake") shake += s.gain * e * 14.0f * kDeg * std::sin(2.0f * kPi * 3.0f * local);
      if (s.kind == "tilt") tilt += s.gain * e * 8.0f * kDeg;
      if (s.kind == "forward") lean += s.gain * e * 5.0f * kDeg;
    }
    rot[static_cast<std::size_t>(bj.spine)] = rx(0.4f * kDeg * breath);
    rot[static_cast<std::size_t>(bj.spine1)] =
        rx(0.8f * kDeg * breath) * ry(0.8f * kDeg * std::sin(2.0f * kPi * tf / 7.0f));
    rot[static_cast<std::size_t>(bj.spine2)] = rx(0.6f * kDeg * breath + 0.3f * lean);
    rot[static_cast<std::size_t>(bj.neck)] = rx(0.4f * (nod + lean) + 1.5f * kDeg) * ry(0.4f * shake);
    rot[static_cast<std::size_t>(bj.head)] = rx(0.6f * nod + 0.5f * lean) * ry(0.6f * shake) * rz(tilt);

    // Chest frame (world) from the root and the spine.
    glm::quat cg = rot[static_cast<std::size_t>(bj.hips)];
    glm::vec3 cp = tr[0];
    for (int j : {bj.spine, bj.spine1, bj.spine2}) {
      cp += cg * sk.offsets[static_cast<std::size_t>(j)];
      cg = cg * rot[static_cast<std::size_t>(j)];
    }
    const glm::quat cg_inv = glm::inverse(cg);
    HandPose hp[2];
    for (int s = 0; s < 2; ++s) {
      const HandPose p = synth.sample(hands[s], cursor[s], tt, s == 0);
      hp[s] = p;
      HandPose c = p;
      c.pos = cg_inv * (p.pos - cp);
      c.palm = cg_inv * p.palm;
      c.fingers = cg_inv * p.fingers;
      solve_arm(sk, bj, s, c, rot);
      finger_rotations(p.shape, bj.fingers[s], s == 0, rot);
    }

    // Eye gaze: toward the addressee with small saccades, or the sign's gaze target.
    glm::vec2 want{0.0f};
    std::string gkind;
    for (const Span& s : gaze)
      if (tt >= s.t0 && tt <= s.t1) gkind = s.kind;
    if (gkind == "up")
      want = {-14.0f, 0.0f};
    else if (gkind == "down")
      want = {16.0f, 0.0f};
    else if (gkind == "side")
      want = {2.0f, -18.0f};
    else if (gkind == "hands") {
      const glm::vec3 dir = glm::normalize(hp[1].pos - glm::vec3(0.0f, 160.0f, 9.0f));
      want = {std::clamp(-std::asin(dir.y) / kDeg, -25.0f, 25.0f),
              std::clamp(std::atan2(dir.x, dir.z) / kDeg, -25.0f, 25.0f)};
    }
    if (tt >= gz.next_saccade) {
      gz.target = glm::vec2(rng.gauss(), rng.gauss()) * 2.5f;
      gz.next_saccade = tt + 0.6 + 1.4 * rng.uniform_d();
    }
    gz.current += (want + gz.target - gz.current) * 0.35f;
    const glm::quat eye = ry(gz.current.y * kDeg) * rx(gz.current.x * kDeg);
    rot[static_cast<std::size_t>(bj.leye)] = eye;
    rot[static_cast<std::size_t>(bj.reye)] = eye;

    jitter.step(rng, rot);
    for (std::size_t j = 0; j < nj; ++j) rot[j] = glm::normalize(rot[j]);
    // The eyes keep the exact gaze (no jitter on them).
    rot[static_cast<std::size_t>(bj.leye)] = eye;
    rot[static_cast<std::size_t>(bj.reye)] = eye;

    // Blendshape weights.
    std::span<float> w(take.weights.data() + std::size_t{f} * kArkitBlendshapeCount, kArkitBlendshapeCount);
    for (const Span& s : face) {
      const float e = envelope(s, tt, 0.12);
      if (e > 0.0f) add_expression(&lex, s.kind, e * s.gain, w);
    }
    if (tt >= next_blink) next_blink = tt + 2.2 + 3.0 * rng.uniform_d();
    const double since = tt - (next_blink - 0.0);
    (void)since;
    // ARKit's eye-look weights follow the eye joints' gaze (pitch down > 0, yaw toward +X > 0).
    const float down = std::clamp(gz.current.x / 25.0f, -1.0f, 1.0f);
    const float yaw = std::clamp(gz.current.y / 25.0f, -1.0f, 1.0f);
    w[look.down_l] += std::max(0.0f, down);
    w[look.down_r] += std::max(0.0f, down);
    w[look.up_l] += std::max(0.0f, -down);
    w[look.up_r] += std::max(0.0f, -down);
    w[look.out_l] += std::max(0.0f, yaw);
    w[look.in_r] += std::max(0.0f, yaw);
    w[look.in_l] += std::max(0.0f, -yaw);
    w[look.out_r] += std::max(0.0f, -yaw);
    jaw_noise = 0.9f * jaw_noise + 0.1f * rng.gauss() * 0.05f;
    w[jaw] += std::max(0.0f, jaw_noise);
    for (float& x : w) x = std::clamp(x, 0.0f, 1.0f);
  }
  // Blinks in a second pass, so that the schedule stays simple.
  add_blinks(take.weights, frames, 1.2, blink_l, blink_r, rng);
  return take;
}

TakeData synthesize_face_training_take(const SignLexicon& lex, const std::string& name, float seconds,
                                       CorpusRng& rng) {
  TakeData take;
  take.name = name;
  const std::uint32_t frames =
      static_cast<std::uint32_t>(std::ceil(static_cast<double>(seconds) * kCorpusRate));
  Motion& mo = take.motion;
  mo.skeleton = make_signer_skeleton();
  mo.frame_time = 1.0 / kCorpusRate;
  mo.frame_count = frames;
  const Skeleton& sk = mo.skeleton;
  const std::size_t nj = sk.joint_count();
  mo.rotations.assign(std::size_t{frames} * nj, glm::quat(1, 0, 0, 0));
  mo.translations.resize(std::size_t{frames} * nj);
  mo.animated_translation.assign(nj, 0);
  mo.animated_translation[0] = 1;
  take.weights.assign(std::size_t{frames} * kArkitBlendshapeCount, 0.0f);
  const BodyJoints bj = body_joints(sk);
  Jitter jitter{std::vector<glm::vec3>(nj, glm::vec3(0.0f)), std::vector<float>(nj, 0.12f * kDeg)};
  for (std::size_t j = 1; j < nj; ++j)
    if (sk.names[j].ends_with('0') || sk.parts[j] == BodyPart::LowerBody) jitter.sigma[j] = 0.0f;
  // Arms down at rest: a fixed relaxed pose solved once.
  std::vector<glm::quat> rest_rot(nj, glm::quat(1, 0, 0, 0));
  {
    HandPose r;
    r.pos = {-20.0f, 92.0f, 14.0f};
    r.palm = glm::normalize(glm::vec3(0.3f, 0.0f, -1.0f));
    r.fingers = glm::normalize(glm::vec3(0.0f, -1.0f, 0.4f));
    r.shape.base = {0.1f, 0.2f, 0.25f, 0.3f, 0.35f};
    r.shape.curl = {0.1f, 0.25f, 0.3f, 0.35f, 0.4f};
    const glm::vec3 chest = sk.offsets[0] + sk.offsets[1] + sk.offsets[2] + sk.offsets[3];
    for (int s = 0; s < 2; ++s) {
      HandPose c = r;
      if (s == 0) {
        c.pos = mirror(c.pos);
        c.palm = mirror(c.palm);
        c.fingers = mirror(c.fingers);
      }
      c.pos -= chest;
      solve_arm(sk, bj, s, c, rest_rot);
      finger_rotations(r.shape, bj.fingers[s], s == 0, rest_rot);
    }
  }
  // Expression keys, blended smoothly (minimum jerk) from one to the next. First a solo pass: each
  // of the 52 blendshapes in turn rises alone to a peak in [0.6, 1] (0.22-0.30 s) and falls back to
  // neutral (0.15-0.22 s), so the face model sees every blendshape's own deformation at high weight.
  // Then, every 0.4-0.9 s, a new combination like the signing takes': one or two of the sign file's
  // expressions (question, negation, big, ...) at gain 0.7-1.2 with up to 3 random blendshapes
  // (60 %), or 1-5 random blendshapes at random weights (40 %); an eye-look direction half of the
  // time; neutral sometimes. Blinks are added over everything afterwards.
  std::vector<const Expression*> expressions;
  for (const auto& entry : lex.expressions) expressions.push_back(&entry.second);
  const auto names = arkit_blendshape_names();
  auto bs = [&](std::string_view n) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return i;
    return std::size_t{0};
  };
  const std::size_t blink_l = bs("eyeBlinkLeft"), blink_r = bs("eyeBlinkRight");
  const std::size_t look_down[2] = {bs("eyeLookDownLeft"), bs("eyeLookDownRight")};
  const std::size_t look_up[2] = {bs("eyeLookUpLeft"), bs("eyeLookUpRight")};
  const std::size_t look_in[2] = {bs("eyeLookInLeft"), bs("eyeLookInRight")};
  const std::size_t look_out[2] = {bs("eyeLookOutLeft"), bs("eyeLookOutRight")};
  constexpr std::uint32_t kSoloKeys = 2 * static_cast<std::uint32_t>(kArkitBlendshapeCount);
  std::vector<float> from(kArkitBlendshapeCount, 0.0f), to(kArkitBlendshapeCount, 0.0f);
  std::uint32_t key = 0;
  double key_t0 = 0.0, key_t1 = 0.3;
  double solo_end = -1.0;  // when the solo pass ended (-1: the take is shorter than it)
  auto next_key = [&](double tt) {
    if (key == kSoloKeys) solo_end = tt;
    from = to;
    std::fill(to.begin(), to.end(), 0.0f);
    double length = 0.0;
    if (key < kSoloKeys) {
      if (key % 2 == 0) {
        to[key / 2] = rng.range(0.6f, 1.0f);
        length = rng.range_d(0.22, 0.30);
      } else {
        length = rng.range_d(0.15, 0.22);
      }
    } else if (rng.uniform() >= 0.1f) {
      if (!expressions.empty() && rng.uniform() < 0.6f) {
        const std::uint32_t ne = 1 + rng.below(2);
        for (std::uint32_t k = 0; k < ne; ++k) {
          const Expression& e = *expressions[rng.below(static_cast<std::uint32_t>(expressions.size()))];
          const float gain = rng.range(0.7f, 1.2f);
          for (const auto& [idx, weight] : e) to[static_cast<std::size_t>(idx)] += weight * gain;
        }
        const std::uint32_t extra = rng.below(4);
        for (std::uint32_t k = 0; k < extra; ++k) {
          const std::uint32_t i = rng.below(kArkitBlendshapeCount);
          to[i] = std::max(to[i], rng.range(0.2f, 1.0f));
        }
      } else {
        const std::uint32_t count = 1 + rng.below(5);
        for (std::uint32_t k = 0; k < count; ++k) {
          const std::uint32_t i = rng.below(kArkitBlendshapeCount);
          to[i] = std::max(to[i], rng.range(0.2f, 1.0f));
        }
      }
      if (rng.uniform() < 0.5f) {
        // A gaze direction as the signing takes write it: both eyes, pitch and yaw in [-0.7, 0.7].
        const float down = rng.range(-0.7f, 0.7f), yaw = rng.range(-0.7f, 0.7f);
        for (int s = 0; s < 2; ++s) {
          to[look_down[s]] += std::max(0.0f, down);
          to[look_up[s]] += std::max(0.0f, -down);
        }
        to[look_out[0]] += std::max(0.0f, yaw);
        to[look_in[1]] += std::max(0.0f, yaw);
        to[look_in[0]] += std::max(0.0f, -yaw);
        to[look_out[1]] += std::max(0.0f, -yaw);
      }
    }
    if (length == 0.0) length = rng.range_d(0.4, 0.9);
    for (float& x : to) x = std::clamp(x, 0.0f, 1.0f);
    ++key;
    key_t0 = tt;
    key_t1 = tt + length;
  };
  next_key(0.0);
  for (std::uint32_t f = 0; f < frames; ++f) {
    const double tt = static_cast<double>(f) / kCorpusRate;
    const float tf = static_cast<float>(tt);
    if (tt >= key_t1) next_key(tt);
    const float u = min_jerk(static_cast<float>((tt - key_t0) / (key_t1 - key_t0)));
    float* w = take.weights.data() + std::size_t{f} * kArkitBlendshapeCount;
    for (std::size_t i = 0; i < static_cast<std::size_t>(kArkitBlendshapeCount); ++i)
      w[i] = std::clamp(from[i] + (to[i] - from[i]) * u, 0.0f, 1.0f);
    std::span<glm::quat> rot(mo.rotations.data() + std::size_t{f} * nj, nj);
    std::span<glm::vec3> tr(mo.translations.data() + std::size_t{f} * nj, nj);
    for (std::size_t j = 0; j < nj; ++j) {
      tr[j] = sk.offsets[j];
      rot[j] = rest_rot[j];
    }
    const float breath = std::sin(2.0f * kPi * tf / 4.0f);
    tr[0] += glm::vec3(0.0f, 0.25f * breath, 0.0f);
    rot[static_cast<std::size_t>(bj.spine1)] = rx(0.8f * kDeg * breath);
    rot[static_cast<std::size_t>(bj.head)] = rx(4.0f * kDeg * std::sin(2.0f * kPi * tf / 6.0f)) *
                                             ry(8.0f * kDeg * std::sin(2.0f * kPi * tf / 9.0f));
    jitter.step(rng, rot);
    for (std::size_t j = 0; j < nj; ++j) rot[j] = glm::normalize(rot[j]);
  }
  // Blinks after the solo pass: 160 ms closures every 2.2-5.2 s over whatever expression is on.
  if (solo_end >= 0.0) add_blinks(take.weights, frames, solo_end + 0.5, blink_l, blink_r, rng);
  return take;
}

}  // namespace signcom::synth
