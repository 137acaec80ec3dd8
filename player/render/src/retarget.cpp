#include "signcom/render/retarget.h"

#include <algorithm>
#include <cassert>
#include <optional>
#include "signcom/core/strfmt.h"
#include "signcom/render/humanoid.h"

#include <glm/gtc/matrix_inverse.hpp>

namespace signcom::render {
namespace {

glm::quat rotation_of(const glm::mat4& m) {
  glm::mat3 r(m);
  for (int i = 0; i < 3; ++i) {
    const float len = glm::length(r[i]);
    if (len > 0.0f) r[i] /= len;
  }
  return glm::normalize(glm::quat_cast(r));
}

// Shortest rotation taking unit vector a onto unit vector b.
glm::quat rotation_between(glm::vec3 a, glm::vec3 b) {
  const float d = glm::dot(a, b);
  if (d > 0.99999f) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  if (d < -0.99999f) {
    glm::vec3 axis = glm::cross(glm::vec3(1, 0, 0), a);
    if (glm::dot(axis, axis) < 1e-6f) axis = glm::cross(glm::vec3(0, 1, 0), a);
    return glm::angleAxis(glm::pi<float>(), glm::normalize(axis));
  }
  const glm::vec3 c = glm::cross(a, b);
  return glm::normalize(glm::quat(1.0f + d, c.x, c.y, c.z));
}

}  // namespace

RigMap RigMap::same_names(const Skeleton& corpus) {
  RigMap m;
  for (const std::string& n : corpus.names) m.entries.push_back({n, n});
  return m;
}

Result<RigMap> RigMap::guess(const Skeleton& corpus, const Avatar& avatar) {
  const HumanoidMap theirs = find_humanoid(avatar);
  if (!theirs.has_signing_core()) {
    std::string lacks;
    for (std::string_view b : {"Hips", "Head", "LeftArm", "LeftForeArm", "RightArm", "RightForeArm"})
      if (theirs.node(b) == kNone) lacks += (lacks.empty() ? "" : ", ") + std::string(b);
    return fail(ErrorCode::not_found, avatar.source,
                strfmt("no humanoid found by {}: no bone for {} (docs/avatar.md lists the conventions read)",
                       convention_name(theirs.convention), lacks));
  }
  const HumanoidMap ours = find_humanoid(corpus);
  RigMap m;
  for (const HumanoidMap::Bone& b : ours.bones) {
    const int n = theirs.node(b.canonical);
    if (n == kNone) continue;
    m.entries.push_back(
        {corpus.names[static_cast<std::size_t>(b.node)], avatar.nodes[static_cast<std::size_t>(n)].name, n});
  }
  return m;
}

Result<Retargeter> Retargeter::create(const Skeleton& corpus, const Avatar& avatar, const RigMap& map,
                                      const RetargetOptions& options) {
  if (!corpus.is_valid() || corpus.joint_count() == 0) {
    return fail(ErrorCode::mismatch, "retarget", "the corpus skeleton is empty or not parents-first");
  }
  Retargeter r;
  r.avatar_ = &avatar;
  r.options_ = options;
  r.corpus_parents_ = corpus.parents;
  r.corpus_bind_offsets_ = corpus.offsets;
  const std::size_t nj = corpus.joint_count();
  const std::size_t nn = avatar.nodes.size();
  r.node_source_.assign(nn, -1);
  std::vector<int> joint_node(nj, kNone);
  for (const RigMapEntry& e : map.entries) {
    const int j = corpus.find(e.corpus);
    const int n = e.avatar_node != kNone && static_cast<std::size_t>(e.avatar_node) < nn
                      ? e.avatar_node
                      : avatar.find_node(e.avatar);
    if (n == kNone) {
      r.report_.missing_in_avatar.push_back(e.avatar);
      continue;
    }
    if (j < 0) continue;
    joint_node[static_cast<std::size_t>(j)] = n;
    r.node_source_[static_cast<std::size_t>(n)] = j;
    r.report_.mapped.push_back(e.corpus + " -> " + e.avatar);
  }
  for (std::size_t j = 0; j < nj; ++j)
    if (joint_node[j] == kNone) r.report_.corpus_unmapped.push_back(corpus.names[j]);
  if (r.report_.mapped.empty())
    return fail(ErrorCode::not_found, avatar.source, "no corpus joint maps to an avatar node");
  r.root_node_ = joint_node[0];

  // Rest world transforms of the avatar, bind world positions of the corpus.
  AvatarPose rest = AvatarPose::rest(avatar);
  std::vector<glm::mat4> world(nn);
  world_matrices(avatar, rest, world);
  std::vector<glm::vec3> corpus_pos(nj);
  for (std::size_t j = 0; j < nj; ++j) {
    const int p = corpus.parents[j];
    corpus_pos[j] = corpus.offsets[j] + (p < 0 ? glm::vec3(0.0f) : corpus_pos[static_cast<std::size_t>(p)]);
  }
  // The corpus's joints under their canonical names (humanoid.h).
  const HumanoidMap canon = find_humanoid(corpus);
  std::vector<std::string> canonical_of(nj);
  for (const HumanoidMap::Bone& b : canon.bones) canonical_of[static_cast<std::size_t>(b.node)] = b.canonical;
  // Y: the avatar's rest facing onto the corpus's bind facing, about the vertical.
  glm::quat facing(1.0f, 0.0f, 0.0f, 0.0f);
  {
    HumanoidMap avatar_bones;  // the mapped joints' nodes under the same canonical names
    std::vector<glm::vec3> avatar_pos(nn);
    for (std::size_t n = 0; n < nn; ++n) avatar_pos[n] = glm::vec3(world[n][3]);
    for (const HumanoidMap::Bone& b : canon.bones) {
      if (joint_node[static_cast<std::size_t>(b.node)] == kNone) continue;
      avatar_bones.bones.push_back({b.canonical, joint_node[static_cast<std::size_t>(b.node)]});
    }
    const BodyFrame fa = body_frame(avatar_bones, avatar_pos);
    const BodyFrame fc = body_frame(canon, corpus_pos);
    if (options.align_facing && fa.from_skeleton && fc.from_skeleton) {
      facing = rotation_between(fa.forward, fc.forward);
      if (glm::dot(fa.forward, fc.forward) < -0.99999f)
        facing = glm::angleAxis(glm::pi<float>(), glm::vec3(0.0f, 1.0f, 0.0f));
      r.report_.facing_turn_deg = glm::degrees(glm::angle(facing));
    }
  }
  r.facing_inverse_ = glm::inverse(facing);
  // C is the identity for the trunk, the head and the eyes (see below). The hand branches into the
  // fingers, whose mean direction leaves the palm's roll free: C there aligns two directions as a
  // frame, the main branch (the middle finger) and the spread across the palm (index to little
  // finger); so does a forearm that carries the fingers itself (no hand bone).
  auto corpus_joint = [&](std::string_view canonical) {
    for (std::size_t k = 0; k < nj; ++k)
      if (canonical_of[k] == canonical && joint_node[k] != kNone) return static_cast<int>(k);
    return -1;
  };
  auto first_joint = [&](std::initializer_list<std::string_view> names) {
    for (std::string_view n : names)
      if (const int k = corpus_joint(n); k >= 0) return k;
    return -1;
  };
  auto avatar_pos = [&](int k) {
    return facing * glm::vec3(world[static_cast<std::size_t>(joint_node[static_cast<std::size_t>(k)])][3]);
  };
  auto frame_of = [](glm::vec3 p, glm::vec3 s) -> std::optional<glm::mat3> {
    if (glm::length(p) < 1e-6f) return std::nullopt;
    const glm::vec3 e1 = glm::normalize(p);
    const glm::vec3 s2 = s - glm::dot(s, e1) * e1;
    if (glm::length(s2) < 0.2f * glm::length(s)) return std::nullopt;  // nearly parallel
    const glm::vec3 e2 = glm::normalize(s2);
    return glm::mat3(e1, e2, glm::cross(e1, e2));
  };
  auto branch_rotation = [&](const std::string& canonical, std::size_t j) -> std::optional<glm::quat> {
    const std::string side = canonical.starts_with("Left")    ? "Left"
                             : canonical.starts_with("Right") ? "Right"
                                                              : "";
    const bool hand =
        canonical == side + "Hand" || (canonical == side + "ForeArm" && corpus_joint(side + "Hand") < 0);
    if (side.empty() || !hand) return std::nullopt;
    const std::string h = side + "Hand";
    const int main = first_joint({h + "Middle1", h + "Middle0", h + "Ring1", h + "Index1"});
    const int a = first_joint({h + "Index1", h + "Index0"});
    const int b = first_joint({h + "Pinky1", h + "Pinky0", h + "Ring1", h + "Ring0"});
    if (main < 0 || a < 0 || b < 0 || a == b) return std::nullopt;
    const auto fc =
        frame_of(corpus_pos[static_cast<std::size_t>(main)] - corpus_pos[j],
                 corpus_pos[static_cast<std::size_t>(a)] - corpus_pos[static_cast<std::size_t>(b)]);
    const glm::vec3 at = facing * glm::vec3(world[static_cast<std::size_t>(joint_node[j])][3]);
    const auto fa = frame_of(avatar_pos(main) - at, avatar_pos(a) - avatar_pos(b));
    if (!fc || !fa) return std::nullopt;
    return glm::normalize(glm::quat_cast(*fc * glm::transpose(*fa)));
  };
  // C * Y * Ga per mapped node; bone directions from the mean of the nearest mapped descendants.
  r.correction_.assign(nn, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  std::vector<glm::quat> joint_c(nj, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  std::vector<std::uint8_t> has_c(nj, 0);
  for (std::size_t j = 0; j < nj; ++j) {
    const int n = joint_node[j];
    if (n == kNone) continue;
    glm::quat c(1.0f, 0.0f, 0.0f, 0.0f);
    bool found = false;
    const std::string& cj = canonical_of[j];
    if (options.align_rest_directions &&
        (cj == "Hips" || cj.starts_with("Spine") || cj == "Neck" || cj == "Head" || cj.ends_with("Eye"))) {
      // The trunk, the head and the eyes stand the same way in every humanoid's rest pose (after
      // the facing turn): what branches off them (legs below the hips joint, a mesh hung from it)
      // is the rig's layout, not a pose to correct.
      found = true;
    } else if (options.align_rest_directions) {
      if (const auto two = branch_rotation(cj, j)) {
        c = *two;
        found = true;
      }
    }
    if (options.align_rest_directions && !found) {
      // Breadth-first over descendants: stop at the first depth with mapped joints.
      std::vector<std::size_t> level{j};
      while (!level.empty() && !found) {
        std::vector<std::size_t> next;
        for (std::size_t k = j + 1; k < nj; ++k) {
          const int p = corpus.parents[k];
          if (p >= 0 && std::find(level.begin(), level.end(), static_cast<std::size_t>(p)) != level.end())
            next.push_back(k);
        }
        glm::vec3 dc(0.0f);
        glm::vec3 da(0.0f);
        int count = 0;
        for (std::size_t k : next) {
          if (joint_node[k] == kNone) continue;
          dc += corpus_pos[k] - corpus_pos[j];
          da += facing * (glm::vec3(world[static_cast<std::size_t>(joint_node[k])][3]) -
                          glm::vec3(world[static_cast<std::size_t>(n)][3]));
          ++count;
        }
        if (count > 0 && glm::length(dc) > 1e-6f && glm::length(da) > 1e-9f) {
          c = rotation_between(glm::normalize(da), glm::normalize(dc));
          found = true;
        }
        level = std::move(next);
      }
    }
    if (!found) {
      // A leaf: keep the correction of the nearest mapped ancestor, so that it stays rigid with it.
      for (int p = corpus.parents[j]; p >= 0; p = corpus.parents[static_cast<std::size_t>(p)]) {
        if (has_c[static_cast<std::size_t>(p)] != 0) {
          c = joint_c[static_cast<std::size_t>(p)];
          break;
        }
      }
    }
    joint_c[j] = c;
    has_c[j] = 1;
    r.correction_[static_cast<std::size_t>(n)] = c * facing * rotation_of(world[static_cast<std::size_t>(n)]);
  }
  // Root translation: world displacement -> the root's parent space; scaled by hip heights.
  if (r.root_node_ != kNone) {
    const int parent = avatar.nodes[static_cast<std::size_t>(r.root_node_)].parent;
    if (parent != kNone)
      r.root_parent_inverse_ = glm::inverse(glm::mat3(world[static_cast<std::size_t>(parent)]));
    const float avatar_height = world[static_cast<std::size_t>(r.root_node_)][3].y;
    const float corpus_height = corpus_pos[0].y * options.corpus_unit_in_metres;
    r.root_scale_ = options.corpus_unit_in_metres *
                    ((avatar_height > 1e-4f && corpus_height > 1e-4f) ? avatar_height / corpus_height : 1.0f);
  }
  r.corpus_world_.resize(nj);
  r.avatar_world_.resize(nn);
  return r;
}

void Retargeter::apply(std::span<const glm::quat> rotations, std::span<const glm::vec3> translations,
                       AvatarPose& pose) {
  assert(rotations.size() == corpus_parents_.size() && translations.size() == corpus_parents_.size());
  const Avatar& a = *avatar_;
  for (std::size_t j = 0; j < corpus_parents_.size(); ++j) {
    const int p = corpus_parents_[j];
    corpus_world_[j] = p < 0 ? rotations[j] : corpus_world_[static_cast<std::size_t>(p)] * rotations[j];
  }
  for (std::size_t n = 0; n < a.nodes.size(); ++n) {
    const int parent = a.nodes[n].parent;
    const glm::quat parent_world =
        parent == kNone ? glm::quat(1.0f, 0.0f, 0.0f, 0.0f) : avatar_world_[static_cast<std::size_t>(parent)];
    const int j = node_source_[n];
    if (j < 0) {
      pose.locals[n].rotation = a.nodes[n].rest.rotation;
      avatar_world_[n] = parent_world * pose.locals[n].rotation;
      continue;
    }
    const glm::quat target = facing_inverse_ * corpus_world_[static_cast<std::size_t>(j)] * correction_[n];
    avatar_world_[n] = target;
    pose.locals[n].rotation = glm::normalize(glm::inverse(parent_world) * target);
  }
  if (options_.root_translation && root_node_ != kNone) {
    const glm::vec3 delta = (translations[0] - corpus_bind_offsets_[0]) * root_scale_;
    pose.locals[static_cast<std::size_t>(root_node_)].translation =
        a.nodes[static_cast<std::size_t>(root_node_)].rest.translation +
        root_parent_inverse_ * (facing_inverse_ * delta);
  }
}

}  // namespace signcom::render
