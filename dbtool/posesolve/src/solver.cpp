// The pose solver (docs/pose-import.md): keypoints -> local joint rotations, frame by frame.
#include "signcom/posesolve/solver.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

#include "keypoints.h"
#include "signcom/core/strfmt.h"

namespace signcom::posesolve {
namespace {

using detail::Keypoints;
using glm::quat;
using glm::vec3;
constexpr float kDeg = std::numbers::pi_v<float> / 180.0f;
const quat kIdentity(1.0f, 0.0f, 0.0f, 0.0f);

// ---- rotation helpers -------------------------------------------------------------------------

// The shortest rotation taking unit vector a to unit vector b.
quat from_to(const vec3& a, const vec3& b) {
  const float d = glm::dot(a, b);
  if (d < -0.999999f) {
    vec3 axis = glm::cross(vec3(1, 0, 0), a);
    if (glm::dot(axis, axis) < 1e-8f) axis = glm::cross(vec3(0, 1, 0), a);
    return glm::angleAxis(std::numbers::pi_v<float>, glm::normalize(axis));
  }
  const vec3 c = glm::cross(a, b);
  return glm::normalize(quat(1.0f + d, c.x, c.y, c.z));
}

// The rotation whose columns are (p, s', p x s'), s' = s made orthogonal to p. p unit, s not parallel.
quat frame(const vec3& p, const vec3& s) {
  const vec3 s2 = glm::normalize(s - glm::dot(s, p) * p);
  return glm::normalize(glm::quat_cast(glm::mat3(p, s2, glm::cross(p, s2))));
}

// q^t (t in [0, 1]) along the short way.
quat power(const quat& q, float t) {
  return glm::slerp(kIdentity, q.w < 0.0f ? -q : q, t);
}

float angle_of(const quat& q) {
  return 2.0f * std::acos(std::clamp(std::fabs(q.w), 0.0f, 1.0f));
}

// q limited to at most `max_angle` radians.
quat clamp_angle(const quat& q, float max_angle) {
  const float a = angle_of(q);
  return a > max_angle ? power(q, max_angle / a) : q;
}

// Twist angle of q about unit axis (radians, signed).
float twist_angle(const quat& q, const vec3& axis) {
  const float proj = glm::dot(vec3(q.x, q.y, q.z), axis);
  return 2.0f * std::atan2(proj, q.w);
}

float angle_between(const vec3& a, const vec3& b) {
  const float la = glm::length(a), lb = glm::length(b);
  if (la < 1e-9f || lb < 1e-9f) return 0.0f;
  return std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0f, 1.0f));
}

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

vec3 safe_normalize(const vec3& v, const vec3& fallback) {
  const float l = glm::length(v);
  return l > 1e-9f ? v / l : fallback;
}

// ---- the skeleton's joints -----------------------------------------------------------------------

// Joint limits of one finger joint: flexion toward the palm and abduction across it, in degrees.
struct Limit {
  float flex_min, flex_max, abd;
};
constexpr Limit kMetacarpal{-25.0f, 35.0f, 20.0f};
constexpr Limit kKnuckle{-45.0f, 110.0f, 35.0f};
constexpr Limit kPip{-10.0f, 120.0f, 20.0f};
constexpr Limit kDip{-30.0f, 100.0f, 20.0f};
constexpr Limit kThumbCmc{-90.0f, 90.0f, 90.0f};
constexpr Limit kThumbMcp{-45.0f, 90.0f, 45.0f};
constexpr Limit kThumbIp{-45.0f, 100.0f, 30.0f};
// Roll of a finger about its own axis at the knuckle (the thumb: at its base, where opposition turns
// it), which lays the finger's next bend into the plane the signer's landmarks bend in; degrees.
constexpr float kFingerRoll = 25.0f;
constexpr float kThumbRoll = 60.0f;
// A bone the signer's landmarks bend this many degrees past its joint's limits counts in the fit
// report (FitReport::finger_joints_at_limit): the p95 floor of the fit is 12 degrees.
constexpr float kFarPastLimit = 12.0f;

// Rest-pose flexion of each finger joint (degrees): a relaxed hand.
constexpr float kRestFlex[5][4] = {
    {10, 10, 10, 0}, {3, 12, 15, 8}, {3, 14, 17, 9}, {3, 16, 19, 10}, {3, 18, 21, 11}};

struct Finger {
  std::array<int, 4> joints{-1, -1, -1, -1};  // chain, parent first
  int count = 0;
  std::array<std::uint32_t, 4> to{};    // hand landmark each bone ends at
  std::array<std::uint32_t, 4> from{};  // and starts at (kVirtualBase: the joint's own place)
  std::array<Limit, 4> limits{};
  int tip_site = -1;        // end site after the last joint
  bool metacarpal = false;  // first joint is Index0-style (wrist to knuckle)
};
constexpr std::uint32_t kVirtualBase = 0xffffffffu;

struct Side {
  int shoulder = -1, arm = -1, forearm = -1, hand = -1;
  std::array<Finger, 5> fingers;  // thumb, index, middle, ring, pinky
  float upper_len = 0.0f, fore_len = 0.0f, hand_len = 0.0f;
  vec3 upper_dir{1, 0, 0}, fore_dir{1, 0, 0};  // bone directions in the joint's own frame (bind)
  quat hand_bind_frame = kIdentity;            // frame(fingers, across) at bind
  vec3 palm_normal{0, -1, 0};                  // bind, toward the palm
  float sign = 1.0f;                           // +1 left (+X), -1 right
  int knuckles[4] = {-1, -1, -1, -1};          // Index1, Middle1, Ring1, Pinky1
};

struct Rig {
  const Skeleton* sk = nullptr;
  std::vector<vec3> bind_pos;  // model space, joints then end sites
  std::vector<int> spine;      // Spine, Spine1, Spine2 (those present)
  int neck = -1, head = -1;
  std::array<Side, 2> side;
  float shoulder_width = 0.0f;
};

vec3 child_offset(const Skeleton& sk, int j) {
  for (std::size_t c = static_cast<std::size_t>(j) + 1; c < sk.joint_count(); ++c)
    if (sk.parents[c] == j) return sk.offsets[c];
  for (const auto& e : sk.end_sites)
    if (e.parent == j) return e.offset;
  return vec3(0.0f);
}

Result<Rig> build_rig(const Skeleton& sk) {
  Rig rig;
  rig.sk = &sk;
  rig.bind_pos.resize(sk.joint_count() + sk.end_sites.size());
  for (std::size_t j = 0; j < sk.joint_count(); ++j)
    rig.bind_pos[j] =
        (sk.parents[j] < 0 ? vec3(0.0f) : rig.bind_pos[static_cast<std::size_t>(sk.parents[j])]) +
        sk.offsets[j];
  for (std::size_t e = 0; e < sk.end_sites.size(); ++e)
    rig.bind_pos[sk.joint_count() + e] =
        rig.bind_pos[static_cast<std::size_t>(sk.end_sites[e].parent)] + sk.end_sites[e].offset;
  for (const char* n : {"Spine", "Spine1", "Spine2", "Spine3"})
    if (int j = sk.find(n); j >= 0) rig.spine.push_back(j);
  rig.neck = sk.find("Neck");
  rig.head = sk.find("Head");
  std::string missing;
  constexpr const char* kFingerNames[5] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};
  for (int s = 0; s < 2; ++s) {
    const std::string p = s == 0 ? "Left" : "Right";
    Side& sd = rig.side[static_cast<std::size_t>(s)];
    sd.sign = s == 0 ? 1.0f : -1.0f;
    sd.shoulder = sk.find(p + "Shoulder");
    sd.arm = sk.find(p + "Arm");
    sd.forearm = sk.find(p + "ForeArm");
    sd.hand = sk.find(p + "Hand");
    for (auto [name, j] : {std::pair{"Arm", sd.arm}, {"ForeArm", sd.forearm}, {"Hand", sd.hand}})
      if (j < 0) missing += (missing.empty() ? "" : ", ") + p + name;
    if (sd.arm < 0 || sd.forearm < 0 || sd.hand < 0) continue;
    sd.upper_len = glm::length(sk.offsets[static_cast<std::size_t>(sd.forearm)]);
    sd.fore_len = glm::length(sk.offsets[static_cast<std::size_t>(sd.hand)]);
    sd.upper_dir = safe_normalize(sk.offsets[static_cast<std::size_t>(sd.forearm)], {sd.sign, 0, 0});
    sd.fore_dir = safe_normalize(sk.offsets[static_cast<std::size_t>(sd.hand)], sd.upper_dir);
    const std::uint32_t base = s == 0 ? detail::kLeftHand : detail::kRightHand;
    for (int fi = 0; fi < 5; ++fi) {
      Finger& f = sd.fingers[static_cast<std::size_t>(fi)];
      const std::string stem = p + "Hand" + kFingerNames[fi];
      if (fi == 0) {
        for (int k = 1; k <= 3; ++k)
          f.joints[static_cast<std::size_t>(f.count++)] = sk.find(stem + std::to_string(k));
        f.from = {base + 1, base + 2, base + 3, 0};
        f.to = {base + 2, base + 3, base + 4, 0};
        f.limits = {kThumbCmc, kThumbMcp, kThumbIp, kThumbIp};
      } else {
        const std::uint32_t mcp = base + 1 + 4 * static_cast<std::uint32_t>(fi);
        const int j0 = sk.find(stem + "0");
        if (j0 >= 0) {
          f.metacarpal = true;
          f.joints[static_cast<std::size_t>(f.count)] = j0;
          f.from[static_cast<std::size_t>(f.count)] = kVirtualBase;
          f.to[static_cast<std::size_t>(f.count)] = mcp;
          f.limits[static_cast<std::size_t>(f.count)] = kMetacarpal;
          ++f.count;
        }
        const Limit lim[3] = {kKnuckle, kPip, kDip};
        for (int k = 1; k <= 3; ++k) {
          f.joints[static_cast<std::size_t>(f.count)] = sk.find(stem + std::to_string(k));
          f.from[static_cast<std::size_t>(f.count)] = mcp + static_cast<std::uint32_t>(k - 1);
          f.to[static_cast<std::size_t>(f.count)] = mcp + static_cast<std::uint32_t>(k);
          f.limits[static_cast<std::size_t>(f.count)] = lim[k - 1];
          ++f.count;
        }
        sd.knuckles[fi - 1] = sk.find(stem + "1");
      }
      bool complete = true;
      for (int k = 0; k < f.count; ++k) complete = complete && f.joints[static_cast<std::size_t>(k)] >= 0;
      if (!complete) {
        f.count = 0;  // a finger the skeleton lacks (or only partly has) is left alone
        continue;
      }
      const int last = f.joints[static_cast<std::size_t>(f.count - 1)];
      for (std::size_t e = 0; e < sk.end_sites.size(); ++e)
        if (sk.end_sites[e].parent == last) f.tip_site = static_cast<int>(sk.joint_count() + e);
    }
    const vec3 hand_pos = rig.bind_pos[static_cast<std::size_t>(sd.hand)];
    const int mid = sd.knuckles[1], idx = sd.knuckles[0], pinky = sd.knuckles[3];
    vec3 fingers = sd.fore_dir, across(0, 0, 1);
    if (mid >= 0) fingers = safe_normalize(rig.bind_pos[static_cast<std::size_t>(mid)] - hand_pos, fingers);
    if (idx >= 0 && pinky >= 0)
      across = rig.bind_pos[static_cast<std::size_t>(idx)] - rig.bind_pos[static_cast<std::size_t>(pinky)];
    sd.hand_bind_frame = frame(fingers, across);
    const vec3 across2 = glm::normalize(across - glm::dot(across, fingers) * fingers);
    sd.palm_normal = glm::normalize(glm::cross(fingers, across2)) * sd.sign;
    // Hand length: wrist to the middle fingertip along the bind chain.
    const Finger& m = sd.fingers[2];
    if (m.count > 0 && m.tip_site >= 0) {
      float len = 0.0f;
      vec3 prev = hand_pos;
      for (int k = m.metacarpal ? 1 : 0; k < m.count; ++k) {
        const vec3 q = rig.bind_pos[static_cast<std::size_t>(m.joints[static_cast<std::size_t>(k)])];
        len += glm::length(q - prev);
        prev = q;
      }
      len += glm::length(rig.bind_pos[static_cast<std::size_t>(m.tip_site)] - prev);
      sd.hand_len = len;
    } else {
      sd.hand_len = 0.75f * sd.fore_len;
    }
  }
  if (!missing.empty())
    return fail(ErrorCode::mismatch, "skeleton",
                "the solver drives the arms and finds no joint " + missing +
                    " (docs/corpus.md names the joints a corpus skeleton has)");
  rig.shoulder_width = glm::length(rig.bind_pos[static_cast<std::size_t>(rig.side[0].arm)] -
                                   rig.bind_pos[static_cast<std::size_t>(rig.side[1].arm)]);
  return rig;
}

// ---- signer proportions ------------------------------------------------------------------------

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

struct Proportions {
  float shoulder_width = 0.0f;
  float arm_len[2] = {0, 0};   // shoulder-elbow + elbow-wrist, body units
  float hand_len[2] = {0, 0};  // wrist to middle fingertip, hand units
  float face_width = 0.0f;     // outer eye corners, face units
};

Proportions measure(const Keypoints& k) {
  using namespace detail;
  Proportions p;
  std::vector<double> sw, arm[2], hand[2], face;
  const int e33 = k.face_slot(33), e263 = k.face_slot(263);
  for (std::uint32_t f = 0; f < k.frames; ++f) {
    if (k.valid(f, kLS) && k.valid(f, kRS)) sw.push_back(glm::length(k.at(f, kLS) - k.at(f, kRS)));
    for (int s = 0; s < 2; ++s) {
      const std::uint32_t sh = s == 0 ? kLS : kRS, el = s == 0 ? kLE : kRE, wr = s == 0 ? kLW : kRW;
      if (k.valid(f, sh) && k.valid(f, el) && k.valid(f, wr))
        arm[s].push_back(glm::length(k.at(f, el) - k.at(f, sh)) + glm::length(k.at(f, wr) - k.at(f, el)));
      const std::uint32_t b = s == 0 ? kLeftHand : kRightHand;
      if (k.valid(f, b))
        hand[s].push_back(
            glm::length(k.at(f, b + 9) - k.at(f, b)) + glm::length(k.at(f, b + 10) - k.at(f, b + 9)) +
            glm::length(k.at(f, b + 11) - k.at(f, b + 10)) + glm::length(k.at(f, b + 12) - k.at(f, b + 11)));
    }
    if (e33 >= 0 && e263 >= 0 && k.valid(f, kFirstFace + static_cast<std::uint32_t>(e33)))
      face.push_back(glm::length(k.at(f, kFirstFace + static_cast<std::uint32_t>(e263)) -
                                 k.at(f, kFirstFace + static_cast<std::uint32_t>(e33))));
  }
  p.shoulder_width = static_cast<float>(percentile(sw, 0.5));
  // Foreshortening only ever shortens a limb seen by one camera: its length is near the top of
  // what the frames show (90th percentile, robust to the odd outlier).
  for (int s = 0; s < 2; ++s) {
    p.arm_len[s] = static_cast<float>(percentile(arm[s], 0.9));
    p.hand_len[s] = static_cast<float>(percentile(hand[s], 0.9));
  }
  // A missing side borrows the other's.
  for (int s = 0; s < 2; ++s) {
    if (p.arm_len[s] <= 0.0f)
      p.arm_len[s] = p.arm_len[1 - s] > 0.0f ? p.arm_len[1 - s] : 2.0f * p.shoulder_width;
    if (p.hand_len[s] <= 0.0f) p.hand_len[s] = p.hand_len[1 - s];
  }
  p.face_width = static_cast<float>(percentile(face, 0.5));
  return p;
}

// ---- per-chain weights (missing points ease to rest) ----------------------------------------------

// 1 where the chain is valid and at least `ease` frames from an invalid frame, 0 where it is invalid,
// smoothstep in between.
std::vector<float> ease_weights(const std::vector<std::uint8_t>& valid, float ease) {
  const std::size_t n = valid.size();
  std::vector<float> dist(n, 1e9f);
  float d = 1e9f;
  for (std::size_t i = 0; i < n; ++i) {
    d = valid[i] ? d + 1.0f : 0.0f;
    dist[i] = d;
  }
  d = 1e9f;
  for (std::size_t i = n; i-- > 0;) {
    d = valid[i] ? d + 1.0f : 0.0f;
    dist[i] = std::min(dist[i], d);
  }
  std::vector<float> w(n);
  for (std::size_t i = 0; i < n; ++i)
    w[i] = ease <= 0.0f ? (valid[i] ? 1.0f : 0.0f) : smoothstep(0.0f, ease, dist[i]);
  return w;
}

// ---- the per-frame solve -------------------------------------------------------------------------

struct FramePose {
  std::vector<quat> local, world;
  std::vector<vec3> pos;  // model space, joints only
};

class Solver {
 public:
  Solver(const Rig& rig, const Proportions& prop, const SolveOptions& opt)
      : rig_(rig), prop_(prop), opt_(opt) {
    const std::size_t n = rig.sk->joint_count();
    pose_.local.assign(n, kIdentity);
    pose_.world.assign(n, kIdentity);
    pose_.pos.assign(n, vec3(0.0f));
    rest_.resize(n, kIdentity);
    make_rest();
  }

  const std::vector<quat>& rest() const { return rest_; }
  // Finger joints solved so far, and those the signer's bone lay outside the joint's limits for.
  std::uint64_t finger_joints() const { return finger_joints_; }
  std::uint64_t finger_joints_at_limit() const { return at_limit_; }

  // Solves frame f of k; weights: arm[2], hand[2], in [0, 1]. Fills locals into out (joint_count).
  void solve(const Keypoints& k, std::uint32_t f, const float arm_w[2], const float hand_w[2],
             std::span<quat> out);

 private:
  void set(int j, const quat& local) {
    const auto u = static_cast<std::size_t>(j);
    const int p = rig_.sk->parents[u];
    pose_.local[u] = local;
    const quat pw = p < 0 ? kIdentity : pose_.world[static_cast<std::size_t>(p)];
    const vec3 pp = p < 0 ? vec3(0.0f) : pose_.pos[static_cast<std::size_t>(p)];
    pose_.world[u] = glm::normalize(pw * local);
    pose_.pos[u] = pp + pw * rig_.sk->offsets[u];
  }
  const quat& world(int j) const { return pose_.world[static_cast<std::size_t>(j)]; }
  const vec3& pos(int j) const { return pose_.pos[static_cast<std::size_t>(j)]; }
  quat parent_world(int j) const {
    const int p = rig_.sk->parents[static_cast<std::size_t>(j)];
    return p < 0 ? kIdentity : world(p);
  }

  // Upper-arm and forearm world rotations pointing the bones along u and v.
  void arm_rotations(const Side& sd, const vec3& u, const vec3& v, quat& upper, quat& fore) const;
  // The joint's local rotation taking its bind bone direction c onto d_local (the parent's frame),
  // flexion and abduction clamped to the joint's limits; *clamped says whether either was
  // kFarPastLimit or more beyond them.
  quat limited(const Side& sd, const Finger& f, int k, const vec3& c, const vec3& d_local,
               bool* clamped) const;
  // l rolled about its bone (within the finger's roll limit) so the next bend follows bend_local,
  // the cross product of the next two source bones (unit lengths) in the parent's frame.
  quat rolled(const Side& sd, const Finger& f, const vec3& c, const quat& l, const vec3& bend_local) const;
  void make_rest();

  const Rig& rig_;
  const Proportions& prop_;
  const SolveOptions& opt_;
  FramePose pose_;
  std::vector<quat> rest_;
  std::uint64_t finger_joints_ = 0, at_limit_ = 0;
};

void Solver::arm_rotations(const Side& sd, const vec3& u, const vec3& v, quat& upper, quat& fore) const {
  const quat parent = parent_world(sd.arm);
  const quat swing = from_to(glm::normalize(parent * sd.upper_dir), u) * parent;
  // The elbow bends the forearm forward (+Z) from the T-pose: that fixes the upper arm's twist
  // whenever the arm is bent; a straight arm keeps the swing's twist.
  const vec3 bend = v - glm::dot(v, u) * u;
  const float bl = glm::length(bend);
  upper = swing;
  if (bl > 1e-4f) {
    const quat matched = frame(u, bend / bl) * glm::inverse(frame(sd.upper_dir, vec3(0, 0, 1)));
    quat m = matched;
    if (glm::dot(m, swing) < 0.0f) m = -m;
    upper = glm::slerp(swing, m, smoothstep(std::sin(5.0f * kDeg), std::sin(20.0f * kDeg), bl));
  }
  fore = from_to(glm::normalize(upper * sd.fore_dir), v) * upper;
}

quat Solver::limited(const Side& sd, const Finger& f, int k, const vec3& c, const vec3& d_local,
                     bool* clamped) const {
  // Flexion toward the palm normal, abduction across, in the joint's bind frame (the hand's axes).
  const vec3 n = glm::normalize(sd.palm_normal - glm::dot(sd.palm_normal, c) * c);
  const vec3 l = glm::cross(c, n);
  const Limit& lim = f.limits[static_cast<std::size_t>(k)];
  float flex = std::atan2(glm::dot(d_local, n), glm::dot(d_local, c)) / kDeg;
  float abd = std::asin(std::clamp(glm::dot(d_local, l), -1.0f, 1.0f)) / kDeg;
  const float flex_c = std::clamp(flex, lim.flex_min, lim.flex_max),
              abd_c = std::clamp(abd, -lim.abd, lim.abd);
  if (clamped) {
    const vec3 d = std::cos(abd_c * kDeg) * (std::cos(flex_c * kDeg) * c + std::sin(flex_c * kDeg) * n) +
                   std::sin(abd_c * kDeg) * l;
    *clamped = angle_between(d, d_local) >= kFarPastLimit * kDeg;
  }
  // Abduction about the palm normal, then flexion about the lateral axis: takes c to
  // cos(abd) (cos(flex) c + sin(flex) n) + sin(abd) l with the joint's anatomical roll (none), where
  // the shortest arc from c would roll a finger that both bends and spreads.
  return glm::angleAxis(flex_c * kDeg, l) * glm::angleAxis(-abd_c * kDeg, n);
}

quat Solver::rolled(const Side& sd, const Finger& f, const vec3& c, const quat& l,
                    const vec3& bend_local) const {
  // The finger's next bend lies in the plane of its next two source bones; roll this joint about its
  // bone so that the child's flexion axis (the bind lateral axis, carried by l) is that plane's normal.
  const float bend = glm::length(bend_local);  // sin of the bend between the two bones
  if (bend < 1e-6f) return l;
  const vec3 n0 = glm::normalize(sd.palm_normal - glm::dot(sd.palm_normal, c) * c);
  const vec3 lat = l * glm::cross(c, n0);
  const vec3 axis = l * c;
  vec3 want = bend_local / bend;
  if (glm::dot(want, lat) < 0.0f) want = -want;  // a backward bend: the same plane, the smaller roll
  const vec3 a = lat - glm::dot(lat, axis) * axis, b = want - glm::dot(want, axis) * axis;
  const float limit = (&f == &sd.fingers[0] ? kThumbRoll : kFingerRoll) * kDeg;
  // A nearly straight finger has no plane to follow: the roll fades in between 10 and 30 degrees of bend.
  const float roll = std::clamp(std::atan2(glm::dot(glm::cross(a, b), axis), glm::dot(a, b)), -limit, limit) *
                     smoothstep(std::sin(10.0f * kDeg), std::sin(30.0f * kDeg), bend);
  return glm::angleAxis(roll, axis) * l;
}

void Solver::make_rest() {
  // Arms hang by the sides, forearms a little forward; wrists straight; fingers relaxed.
  for (const Side& sd : rig_.side) {
    const vec3 u = glm::normalize(vec3(0.22f * sd.sign, -1.0f, 0.12f));
    const vec3 v = glm::normalize(vec3(0.12f * sd.sign, -0.75f, 0.65f));
    quat upper, fore;
    arm_rotations(sd, u, v, upper, fore);
    rest_[static_cast<std::size_t>(sd.arm)] = upper;  // the shoulder's world is identity at rest
    rest_[static_cast<std::size_t>(sd.forearm)] = glm::normalize(glm::inverse(upper) * fore);
    for (int fi = 0; fi < 5; ++fi) {
      const Finger& f = sd.fingers[static_cast<std::size_t>(fi)];
      for (int k = 0; k < f.count; ++k) {
        const int j = f.joints[static_cast<std::size_t>(k)];
        const vec3 c = safe_normalize(child_offset(*rig_.sk, j), sd.fore_dir);
        const vec3 n = sd.palm_normal - glm::dot(sd.palm_normal, c) * c;
        const vec3 axis = safe_normalize(glm::cross(c, n), vec3(0, 0, 1));
        const int slot = (fi == 0 || f.metacarpal) ? k : k + 1;
        rest_[static_cast<std::size_t>(j)] = glm::angleAxis(kRestFlex[fi][std::min(slot, 3)] * kDeg, axis);
      }
    }
  }
}

void Solver::solve(const Keypoints& k, std::uint32_t f, const float arm_w[2], const float hand_w[2],
                   std::span<quat> out) {
  using namespace detail;
  const Skeleton& sk = *rig_.sk;
  for (std::size_t j = 0; j < sk.joint_count(); ++j) set(static_cast<int>(j), kIdentity);

  // Chest: the shoulder line gives the signer's left; up from the hips where they are seen.
  quat chest = kIdentity;
  if (k.valid(f, kLS) && k.valid(f, kRS)) {
    const vec3 x = k.at(f, kLS) - k.at(f, kRS);
    vec3 up(0, 1, 0);
    if (k.valid(f, kLH) && k.valid(f, kRH))
      up = safe_normalize(0.5f * (k.at(f, kLS) + k.at(f, kRS)) - 0.5f * (k.at(f, kLH) + k.at(f, kRH)), up);
    const vec3 xn = safe_normalize(x, vec3(1, 0, 0));
    const vec3 z = safe_normalize(glm::cross(xn, up), vec3(0, 0, 1));
    chest = clamp_angle(glm::normalize(glm::quat_cast(glm::mat3(xn, glm::cross(z, xn), z))), 35.0f * kDeg);
  }
  const float share = rig_.spine.empty() ? 0.0f : 1.0f / static_cast<float>(rig_.spine.size());
  for (int j : rig_.spine) set(j, power(chest, share));

  // Head: from the face (eye corners, chin), else from the nose and ears.
  if (rig_.head >= 0) {
    bool have = false;
    quat head = kIdentity;
    if (k.has_face && k.valid(f, kFirstFace)) {
      auto fp = [&](std::uint16_t m) {
        return k.at(f, kFirstFace + static_cast<std::uint32_t>(k.face_slot(m)));
      };
      const vec3 right = 0.5f * (fp(33) + fp(133)), left = 0.5f * (fp(263) + fp(362));
      const vec3 x = safe_normalize(left - right, vec3(1, 0, 0));
      const vec3 up = 0.5f * (left + right) - fp(152);
      const vec3 z = safe_normalize(glm::cross(x, up), vec3(0, 0, 1));
      head = glm::normalize(glm::quat_cast(glm::mat3(x, glm::cross(z, x), z)));
      have = true;
    } else if (k.valid(f, kLEar) && k.valid(f, kREar) && k.valid(f, kNose)) {
      const vec3 x = safe_normalize(k.at(f, kLEar) - k.at(f, kREar), vec3(1, 0, 0));
      const vec3 fwd = k.at(f, kNose) - 0.5f * (k.at(f, kLEar) + k.at(f, kREar));
      const vec3 y = safe_normalize(glm::cross(fwd, x), vec3(0, 1, 0));
      head = glm::normalize(glm::quat_cast(glm::mat3(x, y, glm::cross(x, y))));
      have = true;
    }
    if (have) {
      const int top = rig_.neck >= 0 ? rig_.neck : rig_.head;
      const quat rel = clamp_angle(glm::normalize(glm::inverse(parent_world(top)) * head), 60.0f * kDeg);
      if (rig_.neck >= 0) set(rig_.neck, power(rel, 0.4f));
      set(rig_.head, rig_.neck >= 0 ? power(rel, 0.6f) : rel);
    } else {
      if (rig_.neck >= 0) set(rig_.neck, kIdentity);
      set(rig_.head, kIdentity);
    }
  }

  for (int s = 0; s < 2; ++s) {
    const Side& sd = rig_.side[static_cast<std::size_t>(s)];
    if (sd.shoulder >= 0) set(sd.shoulder, kIdentity);
    const std::uint32_t sh = s == 0 ? kLS : kRS, el = s == 0 ? kLE : kRE, wr = s == 0 ? kLW : kRW;
    const std::uint32_t hb = s == 0 ? kLeftHand : kRightHand;
    const quat rest_arm = rest_[static_cast<std::size_t>(sd.arm)],
               rest_fore = rest_[static_cast<std::size_t>(sd.forearm)];
    quat upper_l = rest_arm, fore_l = rest_fore, hand_l = kIdentity;
    quat hand_world = kIdentity;
    bool hand_solved = false;
    if (arm_w[s] > 0.0f) {
      // Two-bone IK: the signer's wrist, relative to the shoulder and scaled by arm length, is the
      // target; the signer's elbow is the pole that picks the swivel.
      // The shoulder joint where this frame's chest puts it (pos() holds a joint's place once set).
      const int ap = sk.parents[static_cast<std::size_t>(sd.arm)];
      const vec3 a = ap < 0 ? vec3(0.0f) : pos(ap) + world(ap) * sk.offsets[static_cast<std::size_t>(sd.arm)];
      // Proportions: each bone keeps the signer's direction at the skeleton's length (the source
      // normalised to the skeleton), so the target is the wrist of that normalised arm.
      const vec3 su = safe_normalize(k.at(f, el) - k.at(f, sh), sd.upper_dir);
      const vec3 sv = safe_normalize(k.at(f, wr) - k.at(f, el), su);
      const vec3 pole = a + sd.upper_len * su;
      const vec3 target = pole + sd.fore_len * sv;
      const float la = sd.upper_len, lb = sd.fore_len;
      vec3 to = target - a;
      const float d = std::clamp(glm::length(to), std::fabs(la - lb) + 1e-3f, (la + lb) * 0.9999f);
      const vec3 dir = safe_normalize(to, glm::normalize(vec3(0.2f * sd.sign, -1.0f, 0.1f)));
      const float cos_a = std::clamp((la * la + d * d - lb * lb) / (2.0f * la * d), -1.0f, 1.0f);
      vec3 pv = pole - a;
      pv -= glm::dot(pv, dir) * dir;
      if (glm::length(pv) < 1e-4f * la) {
        pv = vec3(0, -1, -0.3f);  // a straight arm: the elbow points down and back
        pv -= glm::dot(pv, dir) * dir;
      }
      const vec3 pn = safe_normalize(pv, vec3(0, -1, 0));
      const vec3 elbow = a + la * (cos_a * dir + std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a)) * pn);
      const vec3 u = glm::normalize(elbow - a);
      const vec3 v = safe_normalize(a + d * dir - elbow, u);
      quat upper_w, fore_w;
      arm_rotations(sd, u, v, upper_w, fore_w);
      if (hand_w[s] > 0.0f) {
        // Palm frame: wrist to the middle knuckle along the fingers, index to pinky knuckle across.
        const vec3 fingers = safe_normalize(k.at(f, hb + 9) - k.at(f, hb), v);
        const vec3 across = k.at(f, hb + 5) - k.at(f, hb + 17);
        if (glm::length(glm::cross(fingers, across)) > 1e-6f) {
          hand_world = frame(fingers, across) * glm::inverse(sd.hand_bind_frame);
          hand_solved = true;
          // The wrist's twist about the forearm is shared with the forearm (pronation lives there).
          const quat local0 = glm::inverse(fore_w) * hand_world;
          const float twist = twist_angle(local0, sd.fore_dir);
          fore_w = fore_w * glm::angleAxis(twist * opt_.forearm_twist_share, sd.fore_dir);
        }
      }
      const quat pw = parent_world(sd.arm);
      upper_l = glm::normalize(glm::inverse(pw) * upper_w);
      fore_l = glm::normalize(glm::inverse(upper_w) * fore_w);
      upper_l = glm::slerp(rest_arm, glm::dot(rest_arm, upper_l) < 0 ? -upper_l : upper_l, arm_w[s]);
      fore_l = glm::slerp(rest_fore, glm::dot(rest_fore, fore_l) < 0 ? -fore_l : fore_l, arm_w[s]);
    }
    set(sd.arm, upper_l);
    set(sd.forearm, fore_l);
    const float hw = hand_solved ? std::min(hand_w[s], arm_w[s]) : 0.0f;
    if (hand_solved) {
      hand_l = clamp_angle(glm::normalize(glm::inverse(world(sd.forearm)) * hand_world), 110.0f * kDeg);
      hand_l = glm::slerp(kIdentity, hand_l.w < 0 ? -hand_l : hand_l, hw);
    }
    set(sd.hand, hand_l);
    // Fingers: each joint swings its bone onto the signer's, within its limits.
    const float hand_scale = sd.hand_len > 0.0f ? prop_.hand_len[s] / sd.hand_len : 1.0f;
    for (const Finger& fg : sd.fingers) {
      for (int kk = 0; kk < fg.count; ++kk) {
        const int j = fg.joints[static_cast<std::size_t>(kk)];
        const quat rest = rest_[static_cast<std::size_t>(j)];
        if (hw <= 0.0f) {
          set(j, rest);
          continue;
        }
        const vec3 c = safe_normalize(child_offset(sk, j), sd.fore_dir);
        vec3 from;
        if (fg.from[static_cast<std::size_t>(kk)] == kVirtualBase) {
          // Where this joint sits on the signer's hand: the wrist plus its bind offset from the
          // skeleton's wrist, turned with the palm and scaled to the signer's hand.
          const vec3 off =
              rig_.bind_pos[static_cast<std::size_t>(j)] - rig_.bind_pos[static_cast<std::size_t>(sd.hand)];
          from = k.at(f, hb) + hand_scale * (hand_world * off);
        } else {
          from = k.at(f, fg.from[static_cast<std::size_t>(kk)]);
        }
        const vec3 t = safe_normalize(k.at(f, fg.to[static_cast<std::size_t>(kk)]) - from, world(j) * c);
        const vec3 d_local = glm::normalize(glm::inverse(parent_world(j)) * t);
        bool clamped = false;
        quat l = limited(sd, fg, kk, c, d_local, &clamped);
        if (fg.from[static_cast<std::size_t>(kk)] != kVirtualBase &&
            hw >= 1.0f) {  // the phalanges the fit measures
          if (clamped) ++at_limit_;
          ++finger_joints_;
        }
        const int roll_joint = (&fg == &sd.fingers[0] || !fg.metacarpal) ? 0 : 1;
        if (kk == roll_joint && kk + 1 < fg.count) {
          const auto bone = [&](int b) {
            return safe_normalize(
                k.at(f, fg.to[static_cast<std::size_t>(b)]) - k.at(f, fg.from[static_cast<std::size_t>(b)]),
                vec3(0.0f));
          };
          l = rolled(sd, fg, c, l, glm::inverse(parent_world(j)) * glm::cross(bone(kk), bone(kk + 1)));
        }
        l = glm::slerp(rest, glm::dot(rest, l) < 0 ? -l : l, hw);
        set(j, l);
      }
    }
  }
  for (std::size_t j = 0; j < sk.joint_count(); ++j) out[j] = pose_.local[j];
}

// ---- fit ---------------------------------------------------------------------------------------

ErrorStats stats(std::vector<double>& v) {
  ErrorStats s;
  s.count = static_cast<std::uint32_t>(v.size());
  if (v.empty()) return s;
  s.median = percentile(v, 0.5);
  s.p95 = percentile(v, 0.95);
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

}  // namespace

Result<SolvedPose> solve_pose(const import::PoseFile& pose, const Skeleton& skeleton,
                              const SolveOptions& options, std::string_view source) {
  using namespace detail;
  auto rig = build_rig(skeleton);
  if (!rig) return std::unexpected(rig.error());
  auto raw = extract(pose, options.person, options.min_confidence, source);
  if (!raw) return std::unexpected(raw.error());
  const Proportions prop = measure(*raw);
  if (!(prop.shoulder_width > 0.0f))
    return fail(ErrorCode::not_found, std::string(source), "the shoulders are not seen in any frame");
  Keypoints filtered = *raw;
  if (options.filter) {
    const float hand_len = std::max(prop.hand_len[0], prop.hand_len[1]);
    one_euro(filtered, options.one_euro, prop.shoulder_width, hand_len > 0 ? hand_len : 1.0f,
             prop.face_width > 0 ? prop.face_width : 1.0f);
  }
  const Keypoints k = resample(filtered, options.rate);
  const Keypoints ref = resample(*raw, options.rate);

  SolvedPose out;
  for (int s = 0; s < 2; ++s)
    if (prop.hand_len[s] <= 0.0f)
      out.warnings.push_back(
          {ErrorCode::not_found, std::string(source),
           std::string(s == 0 ? "the left" : "the right") + " hand is never seen; it stays at rest"});
  if (!k.has_face && !options.face_neutral.empty())
    out.warnings.push_back(
        {ErrorCode::not_found, std::string(source), "no face landmarks; no face markers made"});

  // Chain validity and ease weights per output frame.
  const std::uint32_t n = k.frames;
  std::vector<std::uint8_t> arm_ok[2], hand_ok[2];
  for (int s = 0; s < 2; ++s) {
    arm_ok[s].resize(n);
    hand_ok[s].resize(n);
    const std::uint32_t sh = s == 0 ? kLS : kRS, el = s == 0 ? kLE : kRE, wr = s == 0 ? kLW : kRW;
    for (std::uint32_t f = 0; f < n; ++f) {
      arm_ok[s][f] = k.valid(f, sh) && k.valid(f, el) && k.valid(f, wr);
      hand_ok[s][f] = arm_ok[s][f] && k.valid(f, s == 0 ? kLeftHand : kRightHand);
    }
  }
  const float ease_frames = static_cast<float>(static_cast<double>(options.ease_seconds) * options.rate);
  std::vector<float> arm_w[2], hand_w[2];
  for (int s = 0; s < 2; ++s) {
    arm_w[s] = ease_weights(arm_ok[s], ease_frames);
    hand_w[s] = ease_weights(hand_ok[s], ease_frames);
  }

  Motion& mo = out.motion;
  mo.skeleton = skeleton;
  mo.frame_time = 1.0 / options.rate;
  mo.frame_count = n;
  const std::size_t nj = skeleton.joint_count();
  mo.rotations.assign(std::size_t{n} * nj, kIdentity);
  mo.translations.resize(std::size_t{n} * nj);
  for (std::uint32_t f = 0; f < n; ++f)
    std::copy(skeleton.offsets.begin(), skeleton.offsets.end(),
              mo.translations.begin() + static_cast<std::ptrdiff_t>(f * nj));
  mo.animated_translation.assign(nj, 0);
  if (nj > 0) mo.animated_translation[0] = 1;
  out.frame_flags.assign(n, 0);

  Solver solver(*rig, prop, options);
  for (std::uint32_t f = 0; f < n; ++f) {
    const float aw[2] = {arm_w[0][f], arm_w[1][f]}, hw[2] = {hand_w[0][f], hand_w[1][f]};
    solver.solve(k, f, aw, hw, std::span<quat>(mo.rotations.data() + std::size_t{f} * nj, nj));
    std::uint8_t flags = 0;
    if (!arm_ok[0][f]) flags |= kLeftArmMissing;
    if (!arm_ok[1][f]) flags |= kRightArmMissing;
    if (!hand_ok[0][f]) flags |= kLeftHandMissing;
    if (!hand_ok[1][f]) flags |= kRightHandMissing;
    if (k.has_face && !k.valid(f, kFirstFace)) flags |= kFaceMissing;
    for (int s = 0; s < 2; ++s)
      if ((aw[s] > 0.0f && aw[s] < 1.0f) || (hw[s] > 0.0f && hw[s] < 1.0f)) flags |= kEased;
    out.frame_flags[f] = flags;
  }

  // Fit through forward kinematics against the raw keypoints (resampled, unfiltered).
  std::vector<double> e_upper, e_fore, e_palm, e_phal, e_tip;
  std::vector<vec3> model(nj + skeleton.end_sites.size());
  for (std::uint32_t f = 0; f < n; ++f) {
    model_space_positions(skeleton, mo.frame_rotations(f), mo.frame_translations(f), model);
    if (out.frame_flags[f] != 0) ++out.fit.flagged_frames;
    for (int s = 0; s < 2; ++s) {
      const Side& sd = rig->side[static_cast<std::size_t>(s)];
      const std::uint32_t sh = s == 0 ? kLS : kRS, el = s == 0 ? kLE : kRE, wr = s == 0 ? kLW : kRW;
      auto mp = [&](int j) { return model[static_cast<std::size_t>(j)]; };
      if (arm_w[s][f] >= 1.0f && ref.valid(f, sh) && ref.valid(f, el) && ref.valid(f, wr)) {
        e_upper.push_back(angle_between(mp(sd.forearm) - mp(sd.arm), ref.at(f, el) - ref.at(f, sh)) / kDeg);
        e_fore.push_back(angle_between(mp(sd.hand) - mp(sd.forearm), ref.at(f, wr) - ref.at(f, el)) / kDeg);
      }
      const std::uint32_t hb = s == 0 ? kLeftHand : kRightHand;
      if (!(hand_w[s][f] >= 1.0f && arm_w[s][f] >= 1.0f && ref.valid(f, hb))) continue;
      for (int q = 0; q < 4; ++q)
        if (sd.knuckles[q] >= 0)
          e_palm.push_back(
              angle_between(mp(sd.knuckles[q]) - mp(sd.hand),
                            ref.at(f, hb + 5 + 4 * static_cast<std::uint32_t>(q)) - ref.at(f, hb)) /
              kDeg);
      const float hand_scale_src = sd.hand_len > 0.0f ? prop.hand_len[s] / sd.hand_len : 1.0f;
      const vec3 fingers = ref.at(f, hb + 9) - ref.at(f, hb), across = ref.at(f, hb + 5) - ref.at(f, hb + 17);
      const bool palm_ok = glm::length(glm::cross(fingers, across)) > 1e-6f && glm::length(fingers) > 1e-6f;
      const quat palm =
          palm_ok ? frame(glm::normalize(fingers), across) * glm::inverse(sd.hand_bind_frame) : kIdentity;
      for (const Finger& fg : sd.fingers) {
        for (int kk = 0; kk < fg.count; ++kk) {
          if (fg.from[static_cast<std::size_t>(kk)] == kVirtualBase) continue;  // the palm's bones, above
          const int j = fg.joints[static_cast<std::size_t>(kk)];
          const vec3 end = kk + 1 < fg.count
                               ? mp(fg.joints[static_cast<std::size_t>(kk + 1)])
                               : (fg.tip_site >= 0 ? model[static_cast<std::size_t>(fg.tip_site)] : mp(j));
          e_phal.push_back(angle_between(end - mp(j), ref.at(f, fg.to[static_cast<std::size_t>(kk)]) -
                                                          ref.at(f, fg.from[static_cast<std::size_t>(kk)])) /
                           kDeg);
        }
        if (fg.count > 0 && fg.tip_site >= 0 && sd.hand_len > 0.0f && palm_ok) {
          // The source finger normalised to the skeleton: its first joint where the skeleton's sits
          // on the source palm, then each bone at the skeleton's length along the source's direction.
          const int j0 = fg.joints[0];
          const vec3 off =
              rig->bind_pos[static_cast<std::size_t>(j0)] - rig->bind_pos[static_cast<std::size_t>(sd.hand)];
          vec3 src = mp(sd.hand) + palm * off;
          const vec3 base = ref.at(f, hb) + hand_scale_src * (palm * off);
          for (int kk = 0; kk < fg.count; ++kk) {
            const std::uint32_t from = fg.from[static_cast<std::size_t>(kk)];
            const vec3 a = from == kVirtualBase ? base : ref.at(f, from);
            const vec3 d = safe_normalize(ref.at(f, fg.to[static_cast<std::size_t>(kk)]) - a, vec3(0.0f));
            const int j = fg.joints[static_cast<std::size_t>(kk)];
            const float len = glm::length(child_offset(skeleton, j));
            src += len * d;
          }
          e_tip.push_back(glm::length(model[static_cast<std::size_t>(fg.tip_site)] - src) / sd.hand_len);
        }
      }
    }
  }
  out.fit.upper_arm = stats(e_upper);
  out.fit.forearm = stats(e_fore);
  out.fit.palm = stats(e_palm);
  out.fit.phalanx = stats(e_phal);
  out.fit.fingertip = stats(e_tip);
  out.fit.frames = n;
  out.fit.finger_joints = solver.finger_joints();
  out.fit.finger_joints_at_limit = solver.finger_joints_at_limit();

  // Face markers: the signer's expression (each marker's offset from its clip median, in the head
  // frame the face itself gives, in face widths) laid onto the neutral face, carried by the Head joint.
  if (k.has_face && !options.face_neutral.empty() && rig->head >= 0 && prop.face_width > 0.0f) {
    const auto table = face_marker_table();
    std::vector<std::vector<int>> slots(options.face_neutral.size());
    const FaceNeutral* eye_l = nullptr;
    const FaceNeutral* eye_r = nullptr;
    for (std::size_t m = 0; m < options.face_neutral.size(); ++m) {
      const FaceNeutral& fn = options.face_neutral[m];
      if (fn.name == "EyeOuterL") eye_l = &fn;
      if (fn.name == "EyeOuterR") eye_r = &fn;
      for (const FaceMarkerSource& src : table) {
        if (src.marker != fn.name) continue;
        std::vector<int> s;
        for (std::uint16_t i : src.primary) s.push_back(k.face_slot(i));
        if (std::find(s.begin(), s.end(), -1) != s.end() || s.empty()) {
          s.clear();
          for (std::uint16_t i : src.fallback) s.push_back(k.face_slot(i));
          if (std::find(s.begin(), s.end(), -1) != s.end()) s.clear();
        }
        slots[m] = std::move(s);
      }
    }
    const float rig_width = eye_l && eye_r ? glm::length(eye_l->position - eye_r->position) : 0.0f;
    if (rig_width > 0.0f) {
      const std::size_t nm = options.face_neutral.size();
      std::vector<vec3> local(std::size_t{n} * nm, vec3(0.0f));
      auto fp = [&](std::uint32_t f, int slot) {
        return k.at(f, kFirstFace + static_cast<std::uint32_t>(slot));
      };
      for (std::uint32_t f = 0; f < n; ++f) {
        if (!k.valid(f, kFirstFace)) continue;
        const vec3 right = 0.5f * (fp(f, k.face_slot(33)) + fp(f, k.face_slot(133)));
        const vec3 left = 0.5f * (fp(f, k.face_slot(263)) + fp(f, k.face_slot(362)));
        const vec3 origin = 0.5f * (left + right);
        const vec3 x = safe_normalize(left - right, vec3(1, 0, 0));
        const vec3 z = safe_normalize(glm::cross(x, origin - fp(f, k.face_slot(152))), vec3(0, 0, 1));
        const glm::mat3 axes(x, glm::cross(z, x), z);
        const glm::mat3 to_head = glm::transpose(axes);
        for (std::size_t m = 0; m < nm; ++m) {
          if (slots[m].empty()) continue;
          vec3 p(0.0f);
          for (int sl : slots[m]) p += fp(f, sl);
          p /= static_cast<float>(slots[m].size());
          local[std::size_t{f} * nm + m] = to_head * (p - origin) / prop.face_width;
        }
      }
      std::vector<vec3> neutral(nm, vec3(0.0f));
      for (std::size_t m = 0; m < nm; ++m) {
        if (slots[m].empty()) continue;
        for (int c = 0; c < 3; ++c) {
          std::vector<double> v;
          for (std::uint32_t f = 0; f < n; ++f)
            if (k.valid(f, kFirstFace)) v.push_back(static_cast<double>(local[std::size_t{f} * nm + m][c]));
          neutral[m][c] = static_cast<float>(percentile(std::move(v), 0.5));
        }
      }
      MarkerSet ms;
      for (const FaceNeutral& fn : options.face_neutral) ms.labels.push_back(fn.name);
      ms.rate = options.rate;
      ms.frame_count = n;
      ms.positions.assign(std::size_t{n} * nm, vec3(0.0f));
      ms.valid.assign(std::size_t{n} * nm, 0);
      const float to_mm = 1000.0f / options.units_per_metre;
      const int head = rig->head;
      for (std::uint32_t f = 0; f < n; ++f) {
        if (!k.valid(f, kFirstFace)) continue;
        // The Head joint's model transform in this frame.
        quat r = kIdentity;
        vec3 p(0.0f);
        std::vector<int> chain;
        for (int j = head; j >= 0; j = skeleton.parents[static_cast<std::size_t>(j)]) chain.push_back(j);
        for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
          const std::size_t idx = std::size_t{f} * nj + static_cast<std::size_t>(*it);
          p += r * mo.translations[idx];
          r = r * mo.rotations[idx];
        }
        for (std::size_t m = 0; m < nm; ++m) {
          vec3 q = options.face_neutral[m].position;
          if (!slots[m].empty()) q += (local[std::size_t{f} * nm + m] - neutral[m]) * rig_width;
          ms.positions[std::size_t{f} * nm + m] = (p + r * q) * to_mm;
          ms.valid[std::size_t{f} * nm + m] = 1;
        }
      }
      out.face = std::move(ms);
    }
  }
  return out;
}

}  // namespace signcom::posesolve
