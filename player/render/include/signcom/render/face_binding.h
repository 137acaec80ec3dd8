#pragma once
// The face model's ARKit-52 blendshape weights -> the avatar's own face targets, by the first
// convention the avatar's targets follow (docs/avatar.md, "Faces", has the tables):
//   arkit      targets named as ARKit's blendshapes (any case; a "prefix." before the name, as in
//              "blendShape1.jawOpen", is ignored): one to one;
//   rocketbox  Rocketbox / VALID heads (`h_expressions.<name>_h`): a table of rules, and every
//              target `h_teeth.t_<name>_h` of the teeth follows the face target `<name>_h`;
//   vrm        VRM expressions (Avatar::expressions: visemes aa ih ou ee oh, blink, happy, angry,
//              sad, surprised) through their morph-target binds.
// A rule computes one value from one or two inputs (a, min(a, b), a * (1 - b), max(0, a - b),
// mean(a, b)) times a gain and adds it to its outputs; driven targets are zeroed first and
// clamped to [0, 1] after, so rules that share a target add up. apply() allocates nothing.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "signcom/render/avatar.h"
#include "signcom/render/pose.h"

namespace signcom::render {

class FaceBinding {
 public:
  enum class Scheme : std::uint8_t { none, arkit, rocketbox, vrm };
  enum class Op : std::uint8_t { copy, min, a_not_b, excess, mean };

  // `names[i]` is the name of weight i in apply()'s input (ARKit names).
  static FaceBinding create(const Avatar& avatar, std::span<const std::string> names);
  // Writes weights into `pose` (weights.size() == names.size()); no allocation.
  void apply(std::span<const float> weights, AvatarPose& pose) const;

  Scheme scheme() const { return scheme_; }
  // Input names no rule reads (what the avatar's face cannot show).
  const std::vector<std::string>& missing() const { return missing_; }
  // One line per rule: "min(jawOpen, mouthFunnel) -> h_expressions.AO_a_h, h_teeth.t_AO_a_h".
  std::vector<std::string> describe(const Avatar& avatar, std::span<const std::string> names) const;
  std::size_t driven_target_count() const { return driven_.size(); }

 private:
  struct Target {
    std::uint32_t mesh;
    std::uint32_t target;
  };
  struct Out {
    Target target;
    float weight;
  };
  struct Rule {
    Op op;
    std::uint32_t a;
    std::uint32_t b;
    float gain;
    std::uint32_t first_out;
    std::uint32_t out_count;
  };
  Scheme scheme_ = Scheme::none;
  std::vector<Rule> rules_;
  std::vector<Out> outs_;
  std::vector<Target> driven_;  // each once
  std::vector<std::string> missing_;
};

std::string_view scheme_name(FaceBinding::Scheme s);

}  // namespace signcom::render
