// signcom-player --socket: the option, and the socket request -> planner utterance mapping
// (ipc_player.h). The socket end to end with the real player is ctest ipc_player_socket.

#include <gtest/gtest.h>

#include <string_view>
#include <vector>

#include "../../../player/app/src/ipc_player.h"
#include "signcom/app/pack_search.h"

namespace signcom::app {
namespace {

TEST(SocketOptions, SocketMakesSayOptional) {
  std::vector<std::string_view> a{"--pack", "p.scpk", "--socket", "/tmp/x.sock", "--realtime"};
  auto o = parse_options(a);
  ASSERT_TRUE(o.has_value()) << o.error().to_string();
  ASSERT_TRUE(o->socket.has_value());
  EXPECT_EQ(*o->socket, "/tmp/x.sock");
  EXPECT_FALSE(o->say.has_value());
  std::vector<std::string_view> b{"--pack", "p.scpk", "--socket"};
  EXPECT_FALSE(parse_options(b).has_value());
  std::vector<std::string_view> c{"--socket", "/tmp/x.sock"};
  // Still needs a pack: none given, and none found where the player looks (a checkout where
  // `make demo` ran has build/demo/sample.scpk, which the player then plays).
  if (!find_default_pack(pack_search_origin())) {
    EXPECT_FALSE(parse_options(c).has_value());
  }
  std::vector<std::string_view> d{"--pack", "p", "--socket", "s", "--say", "A", "--script", "f"};
  EXPECT_FALSE(parse_options(d).has_value());  // not both
}

TEST(SocketMapping, FieldsOneToOne) {
  ipc::SayRequest r;
  ipc::SayItem a;
  a.gloss = "MOI";
  a.reverse = true;
  a.speed = 2.0;
  a.repeat = 3;
  a.location = ipc::Location{"", std::array<double, 3>{0.25, 1.5, -0.1}};
  ipc::SayItem b;
  b.gloss = "AMI";
  b.location = ipc::Location{"left", std::nullopt};
  r.glosses = {a, b};
  auto u = to_utterance(r, 0.5);
  ASSERT_TRUE(u.has_value()) << u.error().to_string();
  ASSERT_EQ(u->signs.size(), 2u);
  ASSERT_EQ(u->clauses.size(), 1u);
  EXPECT_EQ(u->clauses[0].first, 0u);
  EXPECT_EQ(u->clauses[0].count, 2u);
  const plan::SignRequest& s = u->signs[0];
  EXPECT_EQ(s.gloss, "MOI");
  EXPECT_TRUE(s.reverse);
  EXPECT_DOUBLE_EQ(s.speed, 1.0);  // 2 x the 0.5 speed property
  EXPECT_EQ(s.repeat, 3u);
  ASSERT_TRUE(s.location.has_value());
  // Metres, x to the avatar's right -> cm, x toward the signer's left.
  EXPECT_FLOAT_EQ(s.location->x, -25.0f);
  EXPECT_FLOAT_EQ(s.location->y, 150.0f);
  EXPECT_FLOAT_EQ(s.location->z, -10.0f);
  EXPECT_EQ(s.where, "glosses[0]");
  ASSERT_TRUE(u->signs[1].location.has_value());
  EXPECT_EQ(*u->signs[1].location, *plan::locus_position("left"));
  EXPECT_FALSE(u->signs[1].reverse);
  EXPECT_DOUBLE_EQ(u->signs[1].speed, 0.5);
}

TEST(SocketMapping, UnknownLocusNamesIt) {
  ipc::SayRequest r;
  ipc::SayItem a;
  a.gloss = "MOI";
  r.glosses = {a, a};
  r.glosses[1].location = ipc::Location{"behind", std::nullopt};
  auto u = to_utterance(r, 1.0);
  ASSERT_FALSE(u.has_value());
  EXPECT_EQ(u.error().code, ErrorCode::not_found);
  EXPECT_EQ(u.error().where, "glosses[1].location");
  EXPECT_NE(u.error().message.find("'behind'"), std::string::npos);
}

}  // namespace
}  // namespace signcom::app
