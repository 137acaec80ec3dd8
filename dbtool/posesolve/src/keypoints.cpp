// Keypoints: extraction into signer space, depth-scale estimate, One-Euro filter, resampling.
#include "keypoints.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "signcom/core/strfmt.h"

namespace signcom::posesolve::detail {
namespace {

// A hand bone outside [min, max] x its median length in the file marks a failed detection.
constexpr float kMinBoneRatio = 0.5f, kMaxBoneRatio = 2.0f;

constexpr std::array<std::string_view, kBodyPoints> kBodyNames{
    "LEFT_SHOULDER", "RIGHT_SHOULDER", "LEFT_ELBOW", "RIGHT_ELBOW", "LEFT_WRIST", "RIGHT_WRIST",
    "LEFT_HIP",      "RIGHT_HIP",      "NOSE",       "LEFT_EAR",    "RIGHT_EAR"};
constexpr std::array<std::string_view, kHandPoints> kHandNames{"WRIST",
                                                               "THUMB_CMC",
                                                               "THUMB_MCP",
                                                               "THUMB_IP",
                                                               "THUMB_TIP",
                                                               "INDEX_FINGER_MCP",
                                                               "INDEX_FINGER_PIP",
                                                               "INDEX_FINGER_DIP",
                                                               "INDEX_FINGER_TIP",
                                                               "MIDDLE_FINGER_MCP",
                                                               "MIDDLE_FINGER_PIP",
                                                               "MIDDLE_FINGER_DIP",
                                                               "MIDDLE_FINGER_TIP",
                                                               "RING_FINGER_MCP",
                                                               "RING_FINGER_PIP",
                                                               "RING_FINGER_DIP",
                                                               "RING_FINGER_TIP",
                                                               "PINKY_MCP",
                                                               "PINKY_PIP",
                                                               "PINKY_DIP",
                                                               "PINKY_TIP"};

int point_index(const import::PoseComponent& c, std::string_view name) {
  for (std::size_t i = 0; i < c.points.size(); ++i)
    if (c.points[i] == name) return static_cast<int>(i);
  return -1;
}

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Mean coefficient of variation of the lengths of `bones` (pairs of slots) over the frames where both
// ends are valid, with raw z multiplied by `s` (raw points hold (x, -y, -z_raw)).
double length_cv(const Keypoints& k, std::span<const std::array<std::uint32_t, 2>> bones, float s) {
  double sum = 0.0;
  int n = 0;
  for (const auto& b : bones) {
    double m = 0.0, m2 = 0.0;
    int c = 0;
    for (std::uint32_t f = 0; f < k.frames; ++f) {
      if (!k.valid(f, b[0]) || !k.valid(f, b[1])) continue;
      glm::vec3 d = k.at(f, b[0]) - k.at(f, b[1]);
      d.z *= s;
      const double l = glm::length(d);
      m += l;
      m2 += l * l;
      ++c;
    }
    if (c < 5 || m <= 0.0) continue;
    m /= c;
    const double var = std::max(0.0, m2 / c - m * m);
    sum += std::sqrt(var) / m;
    ++n;
  }
  return n > 0 ? sum / n : -1.0;
}

// The z multiplier in [lo, hi] x width (steps of 0.05 x width) with the most constant bone lengths.
float best_depth_scale(const Keypoints& k, std::span<const std::array<std::uint32_t, 2>> bones, float width,
                       float lo, float hi, float fallback) {
  float best = fallback * width;
  double best_cv = 1e30;
  for (float s = lo; s <= hi + 1e-6f; s += 0.05f) {
    const double cv = length_cv(k, bones, s * width);
    if (cv >= 0.0 && cv < best_cv - 1e-9) {
      best_cv = cv;
      best = s * width;
    }
  }
  return best;
}

glm::vec3 catmull_rom(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, const glm::vec3& p3,
                      float t) {
  const float t2 = t * t, t3 = t2 * t;
  return 0.5f * ((2.0f * p1) + (-p0 + p2) * t + (2.0f * p0 - 5.0f * p1 + 4.0f * p2 - p3) * t2 +
                 (-p0 + 3.0f * p1 - 3.0f * p2 + p3) * t3);
}

}  // namespace

int Keypoints::face_slot(std::uint16_t mesh) const {
  for (std::size_t i = 0; i < face_indices.size(); ++i)
    if (face_indices[i] == mesh) return static_cast<int>(i);
  return -1;
}

Result<Keypoints> extract(const import::PoseFile& pose, std::uint32_t person, float min_confidence,
                          std::string_view source) {
  const std::string where(source);
  if (person >= pose.people_count)
    return fail(ErrorCode::bad_value, where,
                strfmt("person {} asked for; the file holds {}", person, pose.people_count));
  if (pose.dims < 2) return fail(ErrorCode::unsupported, where, "points with fewer than 2 coordinates");
  const import::PoseComponent* world = pose.find("POSE_WORLD_LANDMARKS");
  const import::PoseComponent* image = pose.find("POSE_LANDMARKS");
  // The picture decides where the body's points are: the image landmarks whenever they hold the
  // shoulders (x, y as the camera saw them), the world landmarks only for depth (below) or where the
  // file has no image landmarks. docs/pose-import.md, "Keypoints": in the fingerspelling files the
  // world landmarks put the wrists 0.2 to 0.65 shoulder widths away from where the video shows them.
  const bool image_ok =
      image && point_index(*image, "LEFT_SHOULDER") >= 0 && point_index(*image, "RIGHT_SHOULDER") >= 0;
  const import::PoseComponent* body = image_ok ? image : world;
  const import::PoseComponent* depth = image_ok && world && point_index(*world, "LEFT_SHOULDER") >= 0 &&
                                               point_index(*world, "RIGHT_SHOULDER") >= 0
                                           ? world
                                           : nullptr;
  if (!body || point_index(*body, "LEFT_SHOULDER") < 0 || point_index(*body, "RIGHT_SHOULDER") < 0)
    return fail(
        ErrorCode::not_found, where,
        "no POSE_LANDMARKS (or POSE_WORLD_LANDMARKS) component with LEFT_SHOULDER and RIGHT_SHOULDER; "
        "expected a MediaPipe Holistic file");
  const import::PoseComponent* hands[2] = {pose.find("LEFT_HAND_LANDMARKS"),
                                           pose.find("RIGHT_HAND_LANDMARKS")};
  const import::PoseComponent* face = pose.find("FACE_LANDMARKS");

  Keypoints k;
  k.frames = pose.frame_count;
  k.rate = pose.fps;
  k.world_body = body == world;
  k.world_depth = depth != nullptr;
  // The face points: every canonical index the table and the head frame use that the file has.
  if (face) {
    auto want = [&](std::uint16_t mesh) {
      if (k.face_slot(mesh) >= 0) return;
      if (point_index(*face, std::to_string(mesh)) >= 0) k.face_indices.push_back(mesh);
    };
    for (std::uint16_t m : kHeadFramePoints) want(m);
    for (const FaceMarkerSource& s : face_marker_table()) {
      for (std::uint16_t m : s.primary) want(m);
      for (std::uint16_t m : s.fallback) want(m);
    }
    k.has_face = true;
    for (std::uint16_t m : kHeadFramePoints) k.has_face = k.has_face && k.face_slot(m) >= 0;
    if (!k.has_face) k.face_indices.clear();
  }
  k.per_frame = kFirstFace + static_cast<std::uint32_t>(k.face_indices.size());
  k.points.assign(std::size_t{k.frames} * k.per_frame, glm::vec3(0.0f));
  k.ok.assign(std::size_t{k.frames} * k.per_frame, 0);

  // (slot, component, point index within it, is a hand point)
  struct Source {
    std::uint32_t slot;
    const import::PoseComponent* comp;
    int index;
    int group;  // 0 body, 1 hands, 2 face
  };
  std::vector<Source> sources;
  for (std::uint32_t b = 0; b < kBodyPoints; ++b) {
    // The head points (nose, ears) come from the image landmarks' component when the world has none.
    const int i = point_index(*body, kBodyNames[b]);
    if (i >= 0) sources.push_back({b, body, i, 0});
  }
  bool any_hand = false;
  for (int h = 0; h < 2; ++h) {
    if (!hands[h]) continue;
    for (std::uint32_t p = 0; p < kHandPoints; ++p) {
      int i = point_index(*hands[h], kHandNames[p]);
      if (i < 0 && hands[h]->points.size() == kHandPoints) i = static_cast<int>(p);
      if (i >= 0) sources.push_back({(h == 0 ? kLeftHand : kRightHand) + p, hands[h], i, 1});
    }
  }
  for (std::size_t s = 0; s < k.face_indices.size(); ++s)
    sources.push_back({kFirstFace + static_cast<std::uint32_t>(s), face,
                       point_index(*face, std::to_string(k.face_indices[s])), 2});

  // World depth: per frame and body point, the world landmark's -z (metres) and whether it is there.
  std::vector<float> world_z;
  std::vector<std::uint8_t> world_ok;
  std::array<int, kBodyPoints> world_index{};
  if (depth) {
    world_z.assign(std::size_t{k.frames} * kBodyPoints, 0.0f);
    world_ok.assign(std::size_t{k.frames} * kBodyPoints, 0);
    for (std::uint32_t b = 0; b < kBodyPoints; ++b) world_index[b] = point_index(*depth, kBodyNames[b]);
  }
  const float w = std::max<float>(1.0f, pose.width), hgt = std::max<float>(1.0f, pose.height);
  for (std::uint32_t f = 0; f < k.frames; ++f) {
    for (std::uint32_t b = 0; b < kBodyPoints && depth; ++b) {
      if (world_index[b] < 0) continue;
      const std::uint32_t kk = depth->first_point + static_cast<std::uint32_t>(world_index[b]);
      const glm::vec3 v = pose.point(f, person, kk);
      const bool good = finite(v) && pose.point_confidence(f, person, kk) >= min_confidence;
      world_z[std::size_t{f} * kBodyPoints + b] = -v.z;
      world_ok[std::size_t{f} * kBodyPoints + b] = good ? 1 : 0;
    }
    for (const Source& s : sources) {
      const std::uint32_t kk = s.comp->first_point + static_cast<std::uint32_t>(s.index);
      glm::vec3 v = pose.point(f, person, kk);
      const float c = pose.point_confidence(f, person, kk);
      if (s.comp == world) {
        v = {v.x / w, -v.y / hgt, -v.z};
      } else {
        v = {v.x, -v.y, -v.z};  // z scaled below, once the depth scale is known
      }
      const bool good = finite(v) && (s.group == 0 ? c >= min_confidence : c > 0.0f);
      k.points[std::size_t{f} * k.per_frame + s.slot] = v;
      k.ok[std::size_t{f} * k.per_frame + s.slot] = good ? 1 : 0;
    }
    // A hand counts only when all its 21 points are there (MediaPipe gives all or none; a zeroed hand
    // has confidence 0 everywhere).
    for (std::uint32_t base : {kLeftHand, kRightHand}) {
      bool all = true;
      for (std::uint32_t p = 0; p < kHandPoints; ++p) all = all && k.valid(f, base + p);
      for (std::uint32_t p = 0; p < kHandPoints; ++p)
        k.ok[std::size_t{f} * k.per_frame + base + p] = all ? 1 : 0;
      any_hand = any_hand || all;
    }
    if (k.has_face) {
      bool all = true;
      for (std::uint16_t m : kHeadFramePoints)
        all = all && k.valid(f, kFirstFace + static_cast<std::uint32_t>(k.face_slot(m)));
      if (!all)
        for (std::uint32_t s = kFirstFace; s < k.per_frame; ++s) k.ok[std::size_t{f} * k.per_frame + s] = 0;
    }
  }
  if (!any_hand)
    return fail(ErrorCode::not_found, where,
                "no hand points in any frame (LEFT_HAND_LANDMARKS / RIGHT_HAND_LANDMARKS missing or all "
                "confidence 0); a sign needs at least one hand");

  // Depth scales for the image components: MediaPipe's z is relative (to the hips, the wrist, the
  // face centre) and its scale is only roughly the width's; take the one that keeps bones rigid.
  constexpr std::array<std::array<std::uint32_t, 2>, 4> kArmBones{
      {{kLS, kLE}, {kLE, kLW}, {kRS, kRE}, {kRE, kRW}}};
  std::vector<std::array<std::uint32_t, 2>> hand_bones;
  for (std::uint32_t base : {kLeftHand, kRightHand})
    for (auto [a, b] : std::initializer_list<std::array<std::uint32_t, 2>>{
             {0, 5}, {0, 17}, {0, 9}, {5, 6}, {6, 7}, {9, 10}, {10, 11}, {13, 14}, {17, 18}, {1, 2}, {2, 3}})
      hand_bones.push_back({base + a, base + b});
  const bool image_body = !k.world_body;
  if (depth) {
    // The world's depth in the picture's units: metres times (image shoulder width / world shoulder
    // width), medians over the frames that have both shoulders in both.
    std::vector<float> ratio;
    for (std::uint32_t f = 0; f < k.frames; ++f) {
      const std::size_t wf = std::size_t{f} * kBodyPoints;
      if (!k.valid(f, kLS) || !k.valid(f, kRS) || !world_ok[wf + kLS] || !world_ok[wf + kRS]) continue;
      const glm::vec3 l =
          pose.point(f, person, depth->first_point + static_cast<std::uint32_t>(world_index[kLS]));
      const glm::vec3 r =
          pose.point(f, person, depth->first_point + static_cast<std::uint32_t>(world_index[kRS]));
      const float world_width = glm::length(glm::vec3(l.x / w - r.x / w, l.y / hgt - r.y / hgt, l.z - r.z));
      const glm::vec3 d = k.at(f, kLS) - k.at(f, kRS);
      const float image_width = std::hypot(d.x, d.y);
      if (world_width > 1e-6f && image_width > 0.0f) ratio.push_back(image_width / world_width);
    }
    k.body_depth_scale = 0.0f;
    if (!ratio.empty()) {
      std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2),
                       ratio.end());
      k.body_depth_scale = ratio[ratio.size() / 2];
    }
    for (std::uint32_t f = 0; f < k.frames; ++f)
      for (std::uint32_t b = 0; b < kBodyPoints; ++b) {
        const std::size_t i = std::size_t{f} * k.per_frame + b;
        const std::size_t wi = std::size_t{f} * kBodyPoints + b;
        k.points[i].z = world_ok[wi] ? world_z[wi] * k.body_depth_scale : 0.0f;
      }
  } else {
    k.body_depth_scale = world ? 1.0f : best_depth_scale(k, kArmBones, w, 0.0f, 1.0f, 0.25f);
  }
  k.hand_depth_scale = best_depth_scale(k, hand_bones, w, 0.25f, 2.0f, 1.0f);
  for (std::uint32_t f = 0; f < k.frames; ++f) {
    glm::vec3* row = k.points.data() + std::size_t{f} * k.per_frame;
    if (image_body && !depth)
      for (std::uint32_t b = 0; b < kBodyPoints; ++b) row[b].z *= k.body_depth_scale;
    for (std::uint32_t p = kLeftHand; p < kFirstFace; ++p) row[p].z *= k.hand_depth_scale;
    for (std::uint32_t p = kFirstFace; p < k.per_frame; ++p) row[p].z *= w;
  }
  if (image_body) lift_arms(k);
  reject_implausible_hands(k);
  return k;
}

// lift_arms: estimated depths under this share of the bone's length count as "unsure".
constexpr float kLiftSoftness = 0.25f;

static float smooth_unit(float u) {
  u = std::clamp(u, 0.0f, 1.0f);
  return u * u * (3.0f - 2.0f * u);
}

void lift_arms(Keypoints& k) {
  // Each arm bone keeps the picture's x and y; its depth is set from its length so that the bone is
  // as long in 3D in every frame, on the side the estimated depth says (Taylor's lifting, 2000): the
  // estimated depths decide forward or back, the picture decides everything else. Lengths and
  // estimated depths are read from the points as extracted (the elbow's new depth must not change
  // the forearm's estimate); the new depths are chained from the shoulder.
  std::vector<float> z0(std::size_t{k.frames} * kBodyPoints);
  for (std::uint32_t f = 0; f < k.frames; ++f)
    for (std::uint32_t p = 0; p < kBodyPoints; ++p) z0[std::size_t{f} * kBodyPoints + p] = k.at(f, p).z;
  const auto original = [&](std::uint32_t f, std::uint32_t p) {
    glm::vec3 v = k.at(f, p);
    v.z = z0[std::size_t{f} * kBodyPoints + p];
    return v;
  };
  for (auto [a, b] :
       std::initializer_list<std::array<std::uint32_t, 2>>{{kLS, kLE}, {kLE, kLW}, {kRS, kRE}, {kRE, kRW}}) {
    std::vector<float> l3, l2;
    for (std::uint32_t f = 0; f < k.frames; ++f) {
      if (!k.valid(f, a) || !k.valid(f, b)) continue;
      const glm::vec3 d = original(f, b) - original(f, a);
      l3.push_back(glm::length(d));
      l2.push_back(std::hypot(d.x, d.y));
    }
    if (l3.size() < 3) continue;
    std::sort(l3.begin(), l3.end());
    std::sort(l2.begin(), l2.end());
    // The bone's length: its median 3D length with the estimated depth, and never shorter than the
    // longest it looks in the picture (95th percentile of its 2D length).
    const float length = std::max(l3[l3.size() / 2], l2[std::min(l2.size() - 1, l2.size() * 95 / 100)]);
    for (std::uint32_t f = 0; f < k.frames; ++f) {
      if (!k.valid(f, a) || !k.valid(f, b)) continue;
      glm::vec3& child = k.points[std::size_t{f} * k.per_frame + b];
      const glm::vec3& parent = k.points[std::size_t{f} * k.per_frame + a];
      const float dx = child.x - parent.x, dy = child.y - parent.y;
      const float dz = std::sqrt(std::max(0.0f, length * length - dx * dx - dy * dy));
      // Where the estimated depth is near zero (the estimator unsure whether the bone points toward
      // the camera or away), the estimate itself, blended smoothly into the lifted depth, so that the
      // depth passes through zero instead of jumping from one side to the other.
      const float est = z0[std::size_t{f} * kBodyPoints + b] - z0[std::size_t{f} * kBodyPoints + a];
      const float g = smooth_unit(std::abs(est) / (kLiftSoftness * length));
      child.z = parent.z + g * std::copysign(dz, est) + (1.0f - g) * est;
    }
  }
}

void reject_implausible_hands(Keypoints& k) {
  // A hand whose bones are far from their usual lengths in this file is a failed detection (a hand
  // seen edge-on, merged with the other, or a face): it is treated as missing rather than solved.
  for (std::uint32_t base : {kLeftHand, kRightHand}) {
    constexpr std::array<std::array<std::uint32_t, 2>, 19> kBones{{{0, 1},
                                                                   {1, 2},
                                                                   {2, 3},
                                                                   {3, 4},
                                                                   {0, 5},
                                                                   {5, 6},
                                                                   {6, 7},
                                                                   {7, 8},
                                                                   {0, 9},
                                                                   {9, 10},
                                                                   {10, 11},
                                                                   {11, 12},
                                                                   {0, 13},
                                                                   {13, 14},
                                                                   {14, 15},
                                                                   {15, 16},
                                                                   {0, 17},
                                                                   {17, 18},
                                                                   {18, 19}}};
    std::array<float, kBones.size()> median{};
    bool enough = true;
    for (std::size_t b = 0; b < kBones.size() && enough; ++b) {
      std::vector<float> v;
      for (std::uint32_t f = 0; f < k.frames; ++f)
        if (k.valid(f, base))
          v.push_back(glm::length(k.at(f, base + kBones[b][0]) - k.at(f, base + kBones[b][1])));
      enough = v.size() >= 3;
      if (!enough) break;
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      median[b] = v[v.size() / 2];
    }
    if (!enough) continue;  // a hand seen in fewer than 3 frames keeps what it has
    for (std::uint32_t f = 0; f < k.frames; ++f) {
      if (!k.valid(f, base)) continue;
      bool plausible = true;
      for (std::size_t b = 0; b < kBones.size() && plausible; ++b) {
        const float l = glm::length(k.at(f, base + kBones[b][0]) - k.at(f, base + kBones[b][1]));
        plausible = median[b] <= 0.0f || (l > kMinBoneRatio * median[b] && l < kMaxBoneRatio * median[b]);
      }
      if (!plausible)
        for (std::uint32_t p = 0; p < kHandPoints; ++p) k.ok[std::size_t{f} * k.per_frame + base + p] = 0;
    }
  }
}

void one_euro(Keypoints& k, const OneEuroParams& p, float body_scale, float hand_scale, float face_scale) {
  if (k.frames < 2 || !(k.rate > 0.0)) return;
  const float dt = static_cast<float>(1.0 / k.rate);
  auto alpha = [dt](float cutoff) {
    const float tau = 1.0f / (2.0f * std::numbers::pi_v<float> * cutoff);
    return 1.0f / (1.0f + tau / dt);
  };
  const float a_d = alpha(p.derivative_cutoff_hz);
  for (std::uint32_t s = 0; s < k.per_frame; ++s) {
    const float scale = s < kBodyPoints ? body_scale : (s < kFirstFace ? hand_scale : face_scale);
    const float inv = scale > 0.0f ? 1.0f / scale : 1.0f;
    bool started = false;
    glm::vec3 x_hat(0.0f), dx_hat(0.0f);
    for (std::uint32_t f = 0; f < k.frames; ++f) {
      const std::size_t i = std::size_t{f} * k.per_frame + s;
      if (!k.ok[i]) {
        started = false;
        continue;
      }
      const glm::vec3 x = k.points[i];
      if (!started) {
        x_hat = x;
        dx_hat = glm::vec3(0.0f);
        started = true;
        continue;
      }
      const glm::vec3 dx = (x - x_hat) / dt;
      dx_hat += a_d * (dx - dx_hat);
      const float cutoff = p.min_cutoff_hz + p.beta * glm::length(dx_hat) * inv;
      x_hat += alpha(cutoff) * (x - x_hat);
      k.points[i] = x_hat;
    }
  }
}

Keypoints resample(const Keypoints& k, double rate) {
  Keypoints out;
  out.per_frame = k.per_frame;
  out.face_indices = k.face_indices;
  out.world_body = k.world_body;
  out.world_depth = k.world_depth;
  out.has_face = k.has_face;
  out.body_depth_scale = k.body_depth_scale;
  out.hand_depth_scale = k.hand_depth_scale;
  out.rate = rate;
  if (k.frames == 0) return out;
  const double duration = (k.frames - 1) / k.rate;
  out.frames = static_cast<std::uint32_t>(std::floor(duration * rate + 1e-6)) + 1;
  out.points.assign(std::size_t{out.frames} * out.per_frame, glm::vec3(0.0f));
  out.ok.assign(std::size_t{out.frames} * out.per_frame, 0);
  const auto last = static_cast<std::int64_t>(k.frames) - 1;
  for (std::uint32_t f = 0; f < out.frames; ++f) {
    const double u = f / rate * k.rate;
    const auto i1 = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor(u + 1e-9)), last);
    const auto i2 = std::min<std::int64_t>(i1 + 1, last);
    const float t = static_cast<float>(std::clamp(u - static_cast<double>(i1), 0.0, 1.0));
    const auto i0 = std::max<std::int64_t>(i1 - 1, 0), i3 = std::min<std::int64_t>(i2 + 1, last);
    for (std::uint32_t s = 0; s < k.per_frame; ++s) {
      const auto f1 = static_cast<std::uint32_t>(i1), f2 = static_cast<std::uint32_t>(i2);
      const bool v1 = k.valid(f1, s), v2 = k.valid(f2, s);
      if (!v1 || (t > 1e-6f && !v2)) continue;
      const glm::vec3& p1 = k.at(f1, s);
      const glm::vec3& p2 = v2 ? k.at(f2, s) : p1;
      const glm::vec3& p0 =
          k.valid(static_cast<std::uint32_t>(i0), s) ? k.at(static_cast<std::uint32_t>(i0), s) : p1;
      const glm::vec3& p3 =
          k.valid(static_cast<std::uint32_t>(i3), s) ? k.at(static_cast<std::uint32_t>(i3), s) : p2;
      out.points[std::size_t{f} * out.per_frame + s] = catmull_rom(p0, p1, p2, p3, t);
      out.ok[std::size_t{f} * out.per_frame + s] = 1;
    }
  }
  return out;
}

}  // namespace signcom::posesolve::detail
