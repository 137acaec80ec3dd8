#include "signcom/render/humanoid.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <optional>
#include <utility>

#include <glm/geometric.hpp>

namespace signcom::render {
namespace {

constexpr std::array<std::string_view, 62> kCanonical{"Hips",
                                                      "Spine",
                                                      "Spine1",
                                                      "Spine2",
                                                      "Neck",
                                                      "Head",
                                                      "LeftEye",
                                                      "RightEye",
                                                      "LeftShoulder",
                                                      "LeftArm",
                                                      "LeftForeArm",
                                                      "LeftHand",
                                                      "LeftHandThumb1",
                                                      "LeftHandThumb2",
                                                      "LeftHandThumb3",
                                                      "LeftHandIndex0",
                                                      "LeftHandIndex1",
                                                      "LeftHandIndex2",
                                                      "LeftHandIndex3",
                                                      "LeftHandMiddle0",
                                                      "LeftHandMiddle1",
                                                      "LeftHandMiddle2",
                                                      "LeftHandMiddle3",
                                                      "LeftHandRing0",
                                                      "LeftHandRing1",
                                                      "LeftHandRing2",
                                                      "LeftHandRing3",
                                                      "LeftHandPinky0",
                                                      "LeftHandPinky1",
                                                      "LeftHandPinky2",
                                                      "LeftHandPinky3",
                                                      "RightShoulder",
                                                      "RightArm",
                                                      "RightForeArm",
                                                      "RightHand",
                                                      "RightHandThumb1",
                                                      "RightHandThumb2",
                                                      "RightHandThumb3",
                                                      "RightHandIndex0",
                                                      "RightHandIndex1",
                                                      "RightHandIndex2",
                                                      "RightHandIndex3",
                                                      "RightHandMiddle0",
                                                      "RightHandMiddle1",
                                                      "RightHandMiddle2",
                                                      "RightHandMiddle3",
                                                      "RightHandRing0",
                                                      "RightHandRing1",
                                                      "RightHandRing2",
                                                      "RightHandRing3",
                                                      "RightHandPinky0",
                                                      "RightHandPinky1",
                                                      "RightHandPinky2",
                                                      "RightHandPinky3",
                                                      "LeftUpLeg",
                                                      "LeftLeg",
                                                      "LeftFoot",
                                                      "LeftToeBase",
                                                      "RightUpLeg",
                                                      "RightLeg",
                                                      "RightFoot",
                                                      "RightToeBase"};

// A tree of named nodes: avatar nodes or skeleton joints, parents first.
struct Tree {
  std::vector<std::string_view> names;
  std::vector<int> parents;
  std::vector<std::uint8_t> candidate;  // 1: may be a bone
  std::vector<int> depth;

  void finish() {
    depth.assign(names.size(), 0);
    for (std::size_t i = 0; i < names.size(); ++i)
      depth[i] = parents[i] < 0 ? 0 : depth[static_cast<std::size_t>(parents[i])] + 1;
  }
  bool is_ancestor(int a, int n) const {
    for (int p = n; p >= 0; p = parents[static_cast<std::size_t>(p)])
      if (p == a) return true;
    return false;
  }
};

// Canonical name -> node; kNone when unset.
class Assignment {
 public:
  Assignment() { node_.fill(kNone); }
  static int index(std::string_view canonical) {
    for (std::size_t i = 0; i < kCanonical.size(); ++i)
      if (kCanonical[i] == canonical) return static_cast<int>(i);
    return kNone;
  }
  int get(std::string_view canonical) const {
    const int i = index(canonical);
    return i == kNone ? kNone : node_[static_cast<std::size_t>(i)];
  }
  void set(std::string_view canonical, int node) {
    const int i = index(canonical);
    if (i != kNone) node_[static_cast<std::size_t>(i)] = node;
  }
  // When the chest below the neck is not a bone of its own, the last spine bone takes Spine2's
  // place (it carries the shoulders).
  void fold_spine() {
    if (get("Spine2") == kNone && get("Spine1") != kNone) {
      set("Spine2", get("Spine1"));
      set("Spine1", kNone);
    }
  }
  HumanoidMap result(HumanoidMap::Convention c) const {
    HumanoidMap m;
    m.convention = c;
    for (std::size_t i = 0; i < kCanonical.size(); ++i) {
      if (node_[i] != kNone) {
        m.bones.push_back({std::string(kCanonical[i]), node_[i]});
      } else {
        m.missing.emplace_back(kCanonical[i]);
      }
    }
    return m;
  }

 private:
  std::array<int, kCanonical.size()> node_{};
};

// ---- names -------------------------------------------------------------------------------------

// Lower-case words of a node name: the part after the last ':' or '|', split at separators, at
// lower->upper case changes and between letters and digits.
std::vector<std::string> words_of(std::string_view name) {
  if (const auto p = name.find_last_of(":|"); p != std::string_view::npos) name = name.substr(p + 1);
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(std::move(cur));
    cur.clear();
  };
  for (std::size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    if (!cur.empty()) {
      const unsigned char prev = static_cast<unsigned char>(name[i - 1]);
      const bool case_break = std::islower(prev) && std::isupper(c);
      const bool digit_break = (std::isdigit(prev) != 0) != (std::isdigit(c) != 0);
      if (case_break || digit_break) flush();
    }
    cur.push_back(static_cast<char>(std::tolower(c)));
  }
  flush();
  return out;
}

bool is_number(const std::string& w) {
  return !w.empty() && std::all_of(w.begin(), w.end(), [](char c) { return c >= '0' && c <= '9'; });
}

template <std::size_t N>
bool one_of(const std::string& w, const std::array<std::string_view, N>& set) {
  return std::find(set.begin(), set.end(), w) != set.end();
}

enum class Side : std::uint8_t { centre, left, right };
enum class Finger : std::uint8_t { none, thumb, index, middle, ring, pinky };

struct Parsed {
  bool ignore = false;
  Side side = Side::centre;
  Finger finger = Finger::none;
  int number = -1;   // a finger joint's number or phalanx (0 metacarpal, 1..3)
  std::string part;  // body part words joined (no digits), e.g. "upperarm"
};

Parsed parse(std::string_view name) {
  static constexpr std::array<std::string_view, 13> kPrefixes{
      "mixamorig", "bip", "j", "def", "org", "mch", "cc", "base", "rig", "skeleton", "armature", "jnt", "b"};
  static constexpr std::array<std::string_view, 7> kSuffixes{"armature", "jnt", "joint", "bone",
                                                             "bind",     "def", "skin"};
  static constexpr std::array<std::string_view, 13> kIgnore{
      "end", "nub", "tip", "top", "null", "ik", "pole", "target", "twist", "roll", "helper", "ctrl", "share"};
  std::vector<std::string> w = words_of(name);
  std::size_t first = 0;
  // Rig prefixes (and the number after one: Bip01, mixamorig1), then a centre marker (VRoid's C).
  while (first < w.size() && one_of(w[first], kPrefixes) && first + 1 < w.size()) {
    ++first;
    if (first < w.size() && is_number(w[first]) && first + 1 < w.size()) ++first;
  }
  std::size_t last = w.size();
  while (last > first + 1 && one_of(w[last - 1], kSuffixes)) --last;
  Parsed p;
  for (std::size_t i = first; i < last; ++i) {
    const std::string& x = w[i];
    if (one_of(x, kIgnore)) {
      p.ignore = true;
      return p;
    }
    if (x == "left" || x == "l") {
      p.side = Side::left;
    } else if (x == "right" || x == "r") {
      p.side = Side::right;
    } else if (x == "c" && i == first) {
      continue;
    } else if (p.finger == Finger::none && (x == "thumb")) {
      p.finger = Finger::thumb;
    } else if (p.finger == Finger::none && (x == "index" || x == "pointer")) {
      p.finger = Finger::index;
    } else if (p.finger == Finger::none && (x == "middle")) {
      p.finger = Finger::middle;
    } else if (p.finger == Finger::none && (x == "ring")) {
      p.finger = Finger::ring;
    } else if (p.finger == Finger::none && (x == "pinky" || x == "little" || x == "pinkie")) {
      p.finger = Finger::pinky;
    } else if (is_number(x)) {
      if (p.number < 0) p.number = std::stoi(x.substr(0, 6));
    } else if (p.finger != Finger::none && (x == "metacarpal" || x == "meta")) {
      p.number = 0;
    } else if (p.finger != Finger::none && x == "proximal") {
      p.number = 1;
    } else if (p.finger != Finger::none && (x == "intermediate" || x == "medial")) {
      p.number = 2;
    } else if (p.finger != Finger::none && x == "distal") {
      p.number = 3;
    } else {
      p.part += x;
    }
  }
  return p;
}

// The canonical part for a body part's words (side not included), or empty.
std::string_view body_part(const std::string& part, Side side) {
  struct Synonyms {
    std::string_view canonical;
    std::array<std::string_view, 5> words;
  };
  static constexpr std::array<Synonyms, 9> kSided{{
      {"Shoulder", {"shoulder", "clavicle", "collar", "collarbone", "clav"}},
      {"Arm", {"arm", "upperarm", "uparm", "humerus", "bicep"}},
      {"ForeArm", {"forearm", "lowerarm", "elbow", "lowarm", "radius"}},
      {"Hand", {"hand", "wrist", "", "", ""}},
      {"UpLeg", {"upleg", "upperleg", "thigh", "femur", "hip"}},
      {"Leg", {"leg", "lowerleg", "shin", "calf", "knee"}},
      {"Foot", {"foot", "ankle", "", "", ""}},
      {"ToeBase", {"toebase", "toe", "toes", "ball", ""}},
      {"Eye", {"eye", "eyeball", "", "", ""}},
  }};
  static constexpr std::array<Synonyms, 3> kCentre{{
      {"Hips", {"hips", "hip", "pelvis", "", ""}},
      {"Neck", {"neck", "", "", "", ""}},
      {"Head", {"head", "", "", "", ""}},
  }};
  if (part.empty()) return {};
  for (const Synonyms& s :
       side == Side::centre ? std::span<const Synonyms>(kCentre) : std::span<const Synonyms>(kSided))
    for (std::string_view w : s.words)
      if (!w.empty() && w == part) return s.canonical;
  return {};
}

Assignment by_names(const Tree& t) {
  Assignment a;
  auto better = [&](std::string_view canonical, int node) {
    const int cur = a.get(canonical);
    if (cur == kNone || t.depth[static_cast<std::size_t>(node)] < t.depth[static_cast<std::size_t>(cur)])
      a.set(canonical, node);
  };
  // Finger joints per side and finger: (node, number), ordered by depth later.
  std::array<std::array<std::vector<std::pair<int, int>>, 6>, 2> fingers;
  for (std::size_t i = 0; i < t.names.size(); ++i) {
    if (t.candidate[i] == 0) continue;
    const Parsed p = parse(t.names[i]);
    if (p.ignore) continue;
    const int n = static_cast<int>(i);
    if (p.finger != Finger::none) {
      if (p.side == Side::centre) continue;
      fingers[p.side == Side::left ? 0 : 1][static_cast<std::size_t>(p.finger)].push_back({n, p.number});
      continue;
    }
    const std::string_view part = body_part(p.part, p.side);
    if (part.empty()) continue;
    if (p.side == Side::centre) {
      better(part, n);
    } else {
      better(std::string(p.side == Side::left ? "Left" : "Right") + std::string(part), n);
    }
  }
  // Hips by structure when unnamed: the common parent of the thighs.
  if (a.get("Hips") == kNone && a.get("LeftUpLeg") != kNone && a.get("RightUpLeg") != kNone) {
    const int pl = t.parents[static_cast<std::size_t>(a.get("LeftUpLeg"))];
    if (pl >= 0 && pl == t.parents[static_cast<std::size_t>(a.get("RightUpLeg"))]) a.set("Hips", pl);
  }
  // The spine: the chain between the hips and the bone the neck (or the shoulders) hang from.
  int top = kNone;
  if (a.get("Neck") != kNone) {
    top = t.parents[static_cast<std::size_t>(a.get("Neck"))];
  } else if (a.get("LeftShoulder") != kNone) {
    top = t.parents[static_cast<std::size_t>(a.get("LeftShoulder"))];
  } else if (a.get("LeftArm") != kNone) {
    top = t.parents[static_cast<std::size_t>(a.get("LeftArm"))];
  }
  const int hips = a.get("Hips");
  if (top >= 0 && hips != kNone && top != hips && t.is_ancestor(hips, top)) {
    std::vector<int> chain;
    for (int p = top; p >= 0 && p != hips; p = t.parents[static_cast<std::size_t>(p)]) chain.push_back(p);
    std::reverse(chain.begin(), chain.end());  // from the hips up
    a.set("Spine2", chain.back());
    if (chain.size() >= 2) a.set("Spine", chain.front());
    if (chain.size() >= 3) a.set("Spine1", chain[chain.size() / 2]);
  }
  static constexpr std::array<std::string_view, 6> kFingerNames{"",       "Thumb", "Index",
                                                                "Middle", "Ring",  "Pinky"};
  for (int s = 0; s < 2; ++s) {
    const std::string side = s == 0 ? "Left" : "Right";
    const int hand = a.get(side + "Hand");
    for (std::size_t f = 1; f < 6; ++f) {
      auto& joints = fingers[static_cast<std::size_t>(s)][f];
      // Only joints under the hand (when it is known), closest to the hand first.
      std::erase_if(joints, [&](const auto& j) { return hand != kNone && !t.is_ancestor(hand, j.first); });
      std::stable_sort(joints.begin(), joints.end(), [&](const auto& x, const auto& y) {
        return t.depth[static_cast<std::size_t>(x.first)] < t.depth[static_cast<std::size_t>(y.first)];
      });
      const std::string prefix = side + "Hand" + std::string(kFingerNames[f]);
      int next = 1;
      for (const auto& [node, number] : joints) {
        if (f != 1 && number == 0) {  // a metacarpal of a finger
          if (a.get(prefix + "0") == kNone) a.set(prefix + "0", node);
          continue;
        }
        if (next > 3) break;  // a fingertip bone
        a.set(prefix + std::to_string(next), node);
        ++next;
      }
    }
  }
  return a;
}

// ---- VRM ---------------------------------------------------------------------------------------

std::string vrm_to_canonical(std::string_view bone, AvatarFormat format) {
  struct Row {
    std::string_view vrm;
    std::string_view canonical;
  };
  static constexpr std::array<Row, 13> kCentreAndLimbs{{
      {"hips", "Hips"},
      {"spine", "Spine"},
      {"chest", "Spine1"},
      {"upperChest", "Spine2"},
      {"neck", "Neck"},
      {"head", "Head"},
      {"Eye", "Eye"},
      {"Shoulder", "Shoulder"},
      {"UpperArm", "Arm"},
      {"LowerArm", "ForeArm"},
      {"Hand", "Hand"},
      {"UpperLeg", "UpLeg"},
      {"LowerLeg", "Leg"},
  }};
  for (std::size_t i = 0; i < 6; ++i)
    if (bone == kCentreAndLimbs[i].vrm) return std::string(kCentreAndLimbs[i].canonical);
  std::string side;
  std::string_view rest;
  if (bone.starts_with("left")) {
    side = "Left";
    rest = bone.substr(4);
  } else if (bone.starts_with("right")) {
    side = "Right";
    rest = bone.substr(5);
  } else {
    return {};
  }
  for (std::size_t i = 6; i < kCentreAndLimbs.size(); ++i)
    if (rest == kCentreAndLimbs[i].vrm) return side + std::string(kCentreAndLimbs[i].canonical);
  if (rest == "Foot") return side + "Foot";
  if (rest == "Toes") return side + "ToeBase";
  static constexpr std::array<Row, 5> kFingers{
      {{"Thumb", "Thumb"}, {"Index", "Index"}, {"Middle", "Middle"}, {"Ring", "Ring"}, {"Little", "Pinky"}}};
  for (const Row& f : kFingers) {
    if (!rest.starts_with(f.vrm)) continue;
    const std::string_view phalanx = rest.substr(f.vrm.size());
    int n = -1;
    if (f.vrm == "Thumb" && format == AvatarFormat::vrm0) {
      n = phalanx == "Proximal" ? 1 : phalanx == "Intermediate" ? 2 : phalanx == "Distal" ? 3 : -1;
    } else if (f.vrm == "Thumb") {
      n = phalanx == "Metacarpal" ? 1 : phalanx == "Proximal" ? 2 : phalanx == "Distal" ? 3 : -1;
    } else {
      n = phalanx == "Proximal" ? 1 : phalanx == "Intermediate" ? 2 : phalanx == "Distal" ? 3 : -1;
    }
    if (n < 0) return {};
    return side + "Hand" + std::string(f.canonical) + std::to_string(n);
  }
  return {};
}

// three.js's RobotExpressive (docs/rendering.md): no hand joint, the palms hang from LowerArm.
bool is_robot_expressive(const Avatar& a) {
  return a.find_node("UpperArm.L") != kNone && a.find_node("LowerArm.R") != kNone &&
         a.find_node("Palm1.L") != kNone;
}

Tree tree_of(const Avatar& avatar) {
  Tree t;
  const std::size_t n = avatar.nodes.size();
  t.names.resize(n);
  t.parents.resize(n);
  t.candidate.assign(n, avatar.skins.empty() ? 1 : 0);
  for (std::size_t i = 0; i < n; ++i) {
    t.names[i] = avatar.nodes[i].name;
    t.parents[i] = avatar.nodes[i].parent;
    if (avatar.nodes[i].mesh != kNone) t.candidate[i] = 0;
  }
  for (const Skin& s : avatar.skins)
    for (int j : s.joints)
      if (j >= 0 && static_cast<std::size_t>(j) < n) t.candidate[static_cast<std::size_t>(j)] = 1;
  // A skinned avatar whose skeleton root is not itself a joint (a "Hips" node above the joints)
  // keeps its joint ancestors as candidates too.
  if (!avatar.skins.empty()) {
    std::vector<std::uint8_t> joint = t.candidate;
    for (std::size_t i = 0; i < n; ++i) {
      if (joint[i] == 0) continue;
      for (int p = t.parents[i]; p >= 0; p = t.parents[static_cast<std::size_t>(p)])
        if (avatar.nodes[static_cast<std::size_t>(p)].mesh == kNone)
          t.candidate[static_cast<std::size_t>(p)] = 1;
    }
  }
  t.finish();
  return t;
}

}  // namespace

std::span<const std::string_view> canonical_bones() {
  return kCanonical;
}

int HumanoidMap::node(std::string_view canonical) const {
  for (const Bone& b : bones)
    if (b.canonical == canonical) return b.node;
  return kNone;
}

bool HumanoidMap::has_signing_core() const {
  for (std::string_view b : {"Hips", "Head", "LeftArm", "LeftForeArm", "RightArm", "RightForeArm"})
    if (node(b) == kNone) return false;
  return true;
}

std::string_view convention_name(HumanoidMap::Convention c) {
  switch (c) {
    case HumanoidMap::Convention::vrm:
      return "VRM humanoid";
    case HumanoidMap::Convention::robot_expressive:
      return "RobotExpressive table";
    case HumanoidMap::Convention::names:
      return "bone names";
  }
  return "?";
}

HumanoidMap find_humanoid(const Avatar& avatar) {
  if (!avatar.humanoid.empty()) {
    Assignment a;
    for (const HumanoidBone& b : avatar.humanoid) {
      const std::string c = vrm_to_canonical(b.bone, avatar.format);
      if (!c.empty()) a.set(c, b.node);
    }
    a.fold_spine();
    return a.result(HumanoidMap::Convention::vrm);
  }
  if (is_robot_expressive(avatar)) {
    static constexpr std::array<std::pair<std::string_view, std::string_view>, 10> kBody{
        {{"Hips", "Body"},
         {"Spine", "Hips"},
         {"Spine1", "Abdomen"},
         {"Spine2", "Torso"},
         {"Neck", "Neck"},
         {"Head", "Head"},
         {"LeftUpLeg", "UpperLeg.L"},
         {"LeftLeg", "LowerLeg.L"},
         {"RightUpLeg", "UpperLeg.R"},
         {"RightLeg", "LowerLeg.R"}}};
    static constexpr std::array<std::pair<std::string_view, std::string_view>, 14> kArm{
        {{"Shoulder", "Shoulder"},
         {"Arm", "UpperArm"},
         {"ForeArm", "LowerArm"},
         {"HandThumb1", "Thumb"},
         {"HandThumb2", "Thumb2"},
         {"HandIndex0", "Palm1"},
         {"HandIndex1", "Index"},
         {"HandIndex2", "Index2"},
         {"HandMiddle0", "Palm2"},
         {"HandMiddle1", "Middle1"},
         {"HandMiddle2", "Middle2"},
         {"HandRing0", "Palm3"},
         {"HandRing1", "Ring1"},
         {"HandRing2", "Ring2"}}};
    Assignment a;
    // The first node of a name that is not a mesh node (RobotExpressive has a mesh node "Head").
    auto find = [&](const std::string& name) {
      for (std::size_t i = 0; i < avatar.nodes.size(); ++i)
        if (avatar.nodes[i].name == name && avatar.nodes[i].mesh == kNone) return static_cast<int>(i);
      return static_cast<int>(kNone);
    };
    for (const auto& [c, n] : kBody) a.set(c, find(std::string(n)));
    for (const char* side : {"Left", "Right"}) {
      const std::string suffix = std::string_view(side) == "Left" ? ".L" : ".R";
      for (const auto& [c, n] : kArm)
        a.set(std::string(side) + std::string(c), find(std::string(n) + suffix));
    }
    return a.result(HumanoidMap::Convention::robot_expressive);
  }
  Assignment a = by_names(tree_of(avatar));
  a.fold_spine();
  return a.result(HumanoidMap::Convention::names);
}

HumanoidMap find_humanoid(const Skeleton& skeleton) {
  Tree t;
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    t.names.push_back(skeleton.names[i]);
    t.parents.push_back(skeleton.parents[i]);
  }
  t.candidate.assign(t.names.size(), 1);
  t.finish();
  Assignment a = by_names(t);
  a.fold_spine();
  return a.result(HumanoidMap::Convention::names);
}

BodyFrame body_frame(const HumanoidMap& map, std::span<const glm::vec3> positions) {
  BodyFrame f;
  auto pos = [&](std::string_view bone) -> std::optional<glm::vec3> {
    const int n = map.node(bone);
    if (n == kNone || static_cast<std::size_t>(n) >= positions.size()) return std::nullopt;
    return positions[static_cast<std::size_t>(n)];
  };
  std::optional<glm::vec3> left_minus_right;
  for (const auto& [l, r] : {std::pair{"LeftArm", "RightArm"}, std::pair{"LeftShoulder", "RightShoulder"},
                             std::pair{"LeftUpLeg", "RightUpLeg"}}) {
    const auto pl = pos(l);
    const auto pr = pos(r);
    if (pl && pr && glm::length(*pl - *pr) > 1e-6f) {
      left_minus_right = *pl - *pr;
      break;
    }
  }
  const auto hips = pos("Hips");
  const auto head = pos("Head");
  const auto neck = pos("Neck");
  if (hips) f.hips = *hips;
  if (head) f.head = *head;
  f.neck = neck ? *neck : (head && hips ? glm::mix(*hips, *head, 0.8f) : f.head);
  if (const auto la = pos("LeftArm"), ra = pos("RightArm"); la && ra)
    f.shoulder_width = glm::length(*la - *ra);
  if (!left_minus_right) return f;
  glm::vec3 up(0.0f, 1.0f, 0.0f);
  if (hips && head && glm::length(*head - *hips) > 1e-6f) up = glm::normalize(*head - *hips);
  glm::vec3 forward = glm::cross(*left_minus_right, up);
  forward.y = 0.0f;
  if (glm::length(forward) < 1e-6f) return f;
  f.forward = glm::normalize(forward);
  f.left = glm::cross(glm::vec3(0.0f, 1.0f, 0.0f), f.forward);
  f.from_skeleton = true;
  return f;
}

}  // namespace signcom::render
