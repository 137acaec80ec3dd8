#pragma once
// Body parts of the CMU skeleton of tests/data/bvh/pirouette.bvh, by joint name (the file assigns
// none): for tests and benchmarks that pack or cut that clip the way the packer would.

#include <string>

#include "signcom/core/body_part.h"

namespace signcom::test {

inline BodyPart cmu_part(const std::string& name) {
  auto has = [&](const char* s) { return name.find(s) != std::string::npos; };
  const bool finger = has("Thumb") || has("Index") || has("Mid") || has("Ring") || has("Pinky");
  const bool right = !name.empty() && name[0] == 'r';
  if (name == "abdomen" || name == "chest") return BodyPart::Spine;
  if (name == "neck" || name == "head" || has("Eye")) return BodyPart::Head;
  if (finger) return right ? BodyPart::RightFingers : BodyPart::LeftFingers;
  if (has("Collar") || has("Shldr") || has("ForeArm") || has("Hand"))
    return right ? BodyPart::RightUpper : BodyPart::LeftUpper;
  return BodyPart::LowerBody;
}

}  // namespace signcom::test
