#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>

#include "signcom/core/body_part.h"
#include "signcom/core/error.h"
#include "signcom/core/skeleton.h"

using namespace signcom;

TEST(BodyPart, NamesRoundTripAndGroups) {
  for (int i = 0; i < kBodyPartCount; ++i) {
    const auto p = static_cast<BodyPart>(i);
    ASSERT_EQ(parse_body_part(to_string(p)), p);
  }
  EXPECT_EQ(parse_part_mask("UpperBody"), kUpperBodyMask);
  EXPECT_FALSE(parse_part_mask("upperbody").has_value());
  EXPECT_EQ(kUpperBodyMask & part_bit(BodyPart::LowerBody), 0);
  EXPECT_NE(kUpperBodyMask & part_bit(BodyPart::LeftFingers), 0);
}

TEST(Error, ToStringJoinsWhereAndMessage) {
  Error e{ErrorCode::syntax, "a.bvh:3:1", "expected 'ROOT'"};
  EXPECT_EQ(e.to_string(), "a.bvh:3:1: expected 'ROOT'");
  EXPECT_EQ(to_string(ErrorCode::checksum), "checksum");
}

static Skeleton chain() {
  Skeleton s;
  s.names = {"root", "a", "b"};
  s.parents = {kNoParent, 0, 1};
  s.offsets = {glm::vec3(0), glm::vec3(0, 1, 0), glm::vec3(0, 1, 0)};
  s.parts = {BodyPart::LowerBody, BodyPart::Spine, BodyPart::Spine};
  s.end_sites = {{2, glm::vec3(0, 0.5f, 0)}};
  return s;
}

TEST(Skeleton, ValidityChecksParentOrder) {
  Skeleton s = chain();
  EXPECT_TRUE(s.is_valid());
  s.parents[1] = 2;
  EXPECT_FALSE(s.is_valid());
}

TEST(Skeleton, ModelSpacePositionsFollowRotations) {
  const Skeleton s = chain();
  // Rotate joint "a" by 90 degrees about Z: b and the end site swing to -X.
  std::vector<glm::quat> rot(3, glm::quat(1, 0, 0, 0));
  rot[1] = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
  const std::vector<glm::vec3> tr = s.offsets;
  std::vector<glm::vec3> out(4);
  model_space_positions(s, rot, tr, out);
  EXPECT_NEAR(out[1].y, 1.0f, 1e-6f);
  EXPECT_NEAR(out[2].x, -1.0f, 1e-6f);
  EXPECT_NEAR(out[2].y, 1.0f, 1e-6f);
  EXPECT_NEAR(out[3].x, -1.5f, 1e-6f);
}
